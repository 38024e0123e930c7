# The reference copy of the chain before round 3 (tests/unit/preprocess) for the same-process A/B.
qs_add_bench(bench_preprocess SOURCES PreprocessBench.cpp ../../tests/unit/preprocess/ReferencePreprocess.cpp LIBS qs_core)
