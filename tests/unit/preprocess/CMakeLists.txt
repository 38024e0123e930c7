qs_add_test(test_preprocess
  SOURCES
    PreprocessTest.cpp
    PreprocessRealDataTest.cpp
    PreprocessReferenceTest.cpp
    ReferencePreprocess.cpp
  LIBS qs_core)
