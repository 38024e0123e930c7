list(APPEND QS_CORE_SOURCES
  preprocess/LineFitSolve.cpp
  preprocess/LineResampling.cpp
  preprocess/LineSampling.cpp
  preprocess/LineSmoothing.cpp
  preprocess/LineWeights.cpp
  preprocess/PreprocessSpec.cpp
  preprocess/ScanlinePreprocess.cpp
)
# The element-wise float kernels of the weights and the smoothing vectorise only without errno on
# sqrt (-fmath-errno branches to libm per call) and with selects that may be if-converted
# (-fno-trapping-math). Neither changes a value: sqrt, +, *, / stay IEEE (no -ffast-math, no
# contraction), only errno and FP exception flags are not kept (PreprocessReference tests
# compare bit for bit). Included from core/CMakeLists.txt, so the paths are relative to core/.
# LineResampling.cpp and LineSampling.cpp too since round 7 (the element-wise reciprocal kernel has a select).
set_source_files_properties(preprocess/LineWeights.cpp preprocess/LineSmoothing.cpp preprocess/LineResampling.cpp preprocess/LineFitSolve.cpp
  preprocess/LineSampling.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
