list(APPEND QS_CORE_SOURCES
  common/Json.cpp
  common/JsonFields.cpp
  common/MemoryAdvice.cpp
)
