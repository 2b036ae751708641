# End-to-end tests: the real binaries on free loopback ports.
radish_add_test(cli_extractor_test SOURCES cli_extractor_test.cc
  LIBS radish_testing_grpc)
target_compile_definitions(cli_extractor_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(cli_extractor_test radish-extractor radish)

# The Python client (clients/python) over the same protos, with Debian's
# python3-grpcio: the system interpreter, whatever python3 is first on PATH.
find_program(RADISH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RADISH_SYSTEM_PYTHON)
  add_test(NAME python_extractor_client_test
    COMMAND ${RADISH_SYSTEM_PYTHON} -m unittest -v test_extractor_client
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_extractor_client_test PROPERTIES
    ENVIRONMENT "RADISH_EXTRACTOR_BIN=$<TARGET_FILE:radish-extractor>;RADISH_PY_GEN_DIR=${CMAKE_BINARY_DIR}/python-gen"
    TIMEOUT 120)
  add_test(NAME python_index_client_test
    COMMAND ${RADISH_SYSTEM_PYTHON} -m unittest -v test_index_client
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_index_client_test PROPERTIES
    ENVIRONMENT "RADISH_INDEX_BIN=$<TARGET_FILE:radish-index>;RADISH_EXTRACTOR_BIN=$<TARGET_FILE:radish-extractor>;RADISH_PY_GEN_DIR=${CMAKE_BINARY_DIR}/python-gen"
    TIMEOUT 120)
else()
  message(STATUS "no /usr/bin/python3: the Python client tests are not run")
endif()

# The whole stack: both services and the CLI over 40 meshes of shapes-dev.
radish_add_test(stack_e2e_test SOURCES stack_e2e_test.cc
  LIBS radish_testing_grpc radish_eval)
target_compile_definitions(stack_e2e_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(stack_e2e_test radish-extractor radish-index radish)
