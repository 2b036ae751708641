# services/common: what every service shares.

# Descriptor messages <-> the library's types.
radish_add_test(descriptor_convert_test SOURCES descriptor_convert_test.cc
  LIBS radish_descriptor_convert)

# absl::Status <-> grpc::Status and ItemError, error reasons included.
radish_add_test(status_to_grpc_test SOURCES status_to_grpc_test.cc
  LIBS radish_service_common)

# Security and limits.
radish_add_test(bearer_tokens_test SOURCES bearer_tokens_test.cc
  LIBS radish_service_common)
radish_add_test(call_gate_test SOURCES call_gate_test.cc
  LIBS radish_service_common)
radish_add_test(server_security_test SOURCES server_security_test.cc
  LIBS radish_service_common)

# Hostile clients: the accept loop and connection cap, idle streams, the
# worker queues.
radish_add_test(listener_test SOURCES listener_test.cc
  LIBS radish_service_common radish_testing_grpc)
radish_add_test(idle_watch_test SOURCES idle_watch_test.cc
  LIBS radish_service_common)
radish_add_test(worker_pool_test SOURCES worker_pool_test.cc
  LIBS radish_service_common)
radish_add_test(bounded_stream_reactor_test SOURCES bounded_stream_reactor_test.cc
  LIBS radish_service_common radish_proto)

# Observability: log level, request ids, the metrics registry and exposer.
radish_add_test(log_level_test SOURCES log_level_test.cc
  LIBS radish_service_common)
radish_add_test(request_id_test SOURCES request_id_test.cc
  LIBS radish_service_common)
radish_add_test(service_metrics_test SOURCES metrics_test.cc
  LIBS radish_service_metrics radish_testing_http radish_testing_grpc)

# --help, --version, dashed names and usage errors of the three programs.
radish_add_test(program_flags_test SOURCES program_flags_test.cc
  LIBS radish_program_flags absl::flags)
target_compile_definitions(program_flags_test PRIVATE
  RADISH_TEST_PROJECT_VERSION="${PROJECT_VERSION}"
  RADISH_TEST_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
