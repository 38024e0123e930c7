list(APPEND QS_UI_SOURCES
  views/CurvatureInspector.cpp
  views/CurvatureView.cpp
  views/PreviewCurvatureWorker.cpp
  views/PreviewGapOverlay.cpp
  views/PreviewLod.cpp
  views/PreviewMeshLayer.cpp
  views/PreviewView.cpp
)
