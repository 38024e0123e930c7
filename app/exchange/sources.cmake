list(APPEND QS_EXCHANGE_SOURCES
  exchange/OcctExport.cpp
)
