qs_add_bench(bench_exchange SOURCES ExchangeBench.cpp LIBS qs_core)
