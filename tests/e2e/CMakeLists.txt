# End-to-end tests: the real binaries on free loopback ports.
radish_add_test(cli_extractor_test SOURCES cli_extractor_test.cc
  LIBS radish_testing_grpc)
target_compile_definitions(cli_extractor_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(cli_extractor_test radish-extractor radish)
