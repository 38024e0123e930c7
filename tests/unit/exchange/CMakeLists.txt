qs_add_test(test_exchange
  SOURCES
    ReadersTest.cpp
    CadRoundTripTest.cpp
    ExchangeCliTest.cpp
    ScalarFieldPlyTest.cpp
  LIBS qs_core qs_exchange)
# ExchangeCliTest runs quadscan-cli (register, mesh, export) as child processes.
add_dependencies(test_exchange quadscan-cli)
target_compile_definitions(test_exchange PRIVATE QS_CLI_PATH="$<TARGET_FILE:quadscan-cli>")
