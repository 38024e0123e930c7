list(APPEND QS_CORE_SOURCES
  preprocess/PreprocessSpec.cpp
  preprocess/ScanlinePreprocess.cpp
)
