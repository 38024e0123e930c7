list(APPEND QS_CORE_SOURCES
  report/GapReport.cpp
  report/HtmlReport.cpp
)
