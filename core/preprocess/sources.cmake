list(APPEND QS_CORE_SOURCES
  preprocess/LineResampling.cpp
  preprocess/LineSmoothing.cpp
  preprocess/LineWeights.cpp
  preprocess/PreprocessSpec.cpp
  preprocess/ScanlinePreprocess.cpp
)
