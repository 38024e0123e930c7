# What the machine itself does to short timings (no project code): see MachineBench.cpp.
qs_add_bench(bench_machine SOURCES MachineBench.cpp)
