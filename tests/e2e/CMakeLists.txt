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
  # The package as a user installs it: pip into a fresh venv that sees the
  # system's python3-grpcio and python3-protobuf, offline (--no-index); its
  # build generates the stubs. The tests then run with that venv's python.
  set(RADISH_PY_VENV ${CMAKE_BINARY_DIR}/python-venv)
  add_test(NAME python_client_install
    COMMAND sh -c "rm -rf '${RADISH_PY_VENV}' && '${RADISH_SYSTEM_PYTHON}' -m venv --system-site-packages '${RADISH_PY_VENV}' && '${RADISH_PY_VENV}/bin/pip' install --no-index --no-input --disable-pip-version-check --quiet '${PROJECT_SOURCE_DIR}/clients/python' && cd / && '${RADISH_PY_VENV}/bin/python' -c 'import radish_client, os; assert os.path.exists(os.path.join(os.path.dirname(radish_client.__file__), \"py.typed\")); print(radish_client.__file__)'")
  set_tests_properties(python_client_install PROPERTIES
    FIXTURES_SETUP python_client TIMEOUT 180 LABELS e2e)
  set(RADISH_PY_ENV
    "RADISH_EXTRACTOR_BIN=$<TARGET_FILE:radish-extractor>"
    "RADISH_INDEX_BIN=$<TARGET_FILE:radish-index>"
    "RADISH_CLI_BIN=$<TARGET_FILE:radish>")
  foreach(name package extractor_client index_client security)
    add_test(NAME python_${name}_test
      COMMAND ${RADISH_PY_VENV}/bin/python -m unittest -v test_${name}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_${name}_test PROPERTIES
      ENVIRONMENT "${RADISH_PY_ENV}" TIMEOUT 300 LABELS e2e
      FIXTURES_REQUIRED python_client)
  endforeach()
  # The package's type hints, by mypy over its sources (clients/python/mypy.ini);
  # skipped where python3-mypy (deploy/setup.sh) is not installed.
  add_test(NAME python_client_mypy_test
    COMMAND sh -c "if ! '${RADISH_PY_VENV}/bin/python' -c 'import mypy' 2>/dev/null; then echo 'mypy is not installed (apt-get install python3-mypy): not checked'; exit 77; fi; exec '${RADISH_PY_VENV}/bin/python' -m mypy --cache-dir '${CMAKE_BINARY_DIR}/mypy-cache' --config-file mypy.ini"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/clients/python)
  set_tests_properties(python_client_mypy_test PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS e2e FIXTURES_REQUIRED python_client)
else()
  message(STATUS "no /usr/bin/python3: the Python client tests are not run")
endif()

# The whole stack: both services and the CLI over 40 meshes of shapes-dev.
radish_add_test(stack_e2e_test SOURCES stack_e2e_test.cc
  LIBS radish_testing_grpc radish_eval radish_baselines)
target_compile_definitions(stack_e2e_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(stack_e2e_test radish-extractor radish-index radish)

# Malformed protobuf fields against both real binaries.
radish_add_test(malformed_requests_test SOURCES malformed_requests_test.cc
  LIBS radish_testing_grpc radish_descriptor_convert radish_proto)
target_compile_definitions(malformed_requests_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(malformed_requests_test radish-extractor radish-index)

# TLS, bearer tokens and message limits on the real binaries and the CLI;
# certificates come from the openssl command at test time.
radish_add_test(security_e2e_test SOURCES security_e2e_test.cc test_certs.cc
  LIBS radish_proto radish_testing_grpc)
target_compile_definitions(security_e2e_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(security_e2e_test radish-extractor radish-index radish)

# Hostile clients (issue 18): busy ports, bad --listen and TLS files, empty
# token lists, connection floods under a low fd limit, idle and crowding
# streams, against both real binaries.
radish_add_test(hostile_clients_test SOURCES hostile_clients_test.cc test_certs.cc
  LIBS radish_proto radish_testing_grpc radish_descriptor_convert)
target_compile_definitions(hostile_clients_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(hostile_clients_test radish-extractor radish-index)

# --help, --version, dashed names and usage errors of the three programs.
radish_add_test(program_flags_e2e_test SOURCES program_flags_e2e_test.cc
  LIBS radish_testing_grpc)
target_compile_definitions(program_flags_e2e_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>"
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>"
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(program_flags_e2e_test radish-extractor radish-index radish)
