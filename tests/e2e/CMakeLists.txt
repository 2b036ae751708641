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
  set(RADISH_PY_ENV
    "RADISH_EXTRACTOR_BIN=$<TARGET_FILE:radish-extractor>"
    "RADISH_INDEX_BIN=$<TARGET_FILE:radish-index>"
    "RADISH_PY_GEN_DIR=${CMAKE_BINARY_DIR}/python-gen")
  foreach(name extractor_client index_client)
    add_test(NAME python_${name}_test
      COMMAND ${RADISH_SYSTEM_PYTHON} -m unittest -v test_${name}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_${name}_test PROPERTIES
      ENVIRONMENT "${RADISH_PY_ENV}" TIMEOUT 120)
  endforeach()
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
