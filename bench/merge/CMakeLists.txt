qs_add_bench(bench_merge SOURCES MergeBench.cpp LIBS qs_core)
