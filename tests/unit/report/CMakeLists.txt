qs_add_test(test_report SOURCES HtmlReportTest.cpp LIBS qs_core)
# The end-to-end case runs `quadscan-cli scan` and `quadscan-cli report` as child processes.
add_dependencies(test_report quadscan-cli)
target_compile_definitions(test_report PRIVATE QS_CLI_PATH="$<TARGET_FILE:quadscan-cli>")
