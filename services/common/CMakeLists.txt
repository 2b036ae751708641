# radish_service_common: what every gRPC service shares.
find_package(OpenSSL REQUIRED)
add_library(radish_service_common STATIC status_to_grpc.cc server_main.cc
  worker_pool.cc log_level.cc request_log_interceptor.cc server_security.cc
  bearer_tokens.cc call_gate.cc listener.cc idle_watch.cc)
# radish_proto for the error reason on the wire (status_to_grpc.h).
target_link_libraries(radish_service_common
  PUBLIC gRPC::grpc++ radish_proto absl::status absl::flags absl::flags_usage absl::time
    absl::flat_hash_map absl::flat_hash_set absl::synchronization spdlog::spdlog
  PRIVATE gRPC::grpc++_reflection absl::strings absl::str_format
    OpenSSL::Crypto)

# The security and limit flags of both servers (a library of its own so the
# CLI, which links radish_service_common, does not get them).
add_library(radish_server_flags STATIC server_flags.cc)
target_link_libraries(radish_server_flags PUBLIC radish_service_common
  PRIVATE absl::flags absl::flags_reflection absl::strings)

# Descriptor messages <-> the descriptor library's types, for every service
# and client that handles descriptors.
add_library(radish_descriptor_convert STATIC descriptor_convert.cc)
target_link_libraries(radish_descriptor_convert PUBLIC radish_record radish_proto)

# radish_service_metrics: the Prometheus registry, /metrics exposer and the
# per-call metrics interceptor. Only services link it; the libraries never do.
find_package(prometheus-cpp CONFIG REQUIRED)
add_library(radish_service_metrics STATIC metrics.cc observability.cc
  request_metrics_interceptor.cc)
target_link_libraries(radish_service_metrics
  PUBLIC radish_service_common prometheus-cpp::core prometheus-cpp::pull
  PRIVATE absl::strings spdlog::spdlog)

# radish_program_flags: --help, --version and dashed flag names for the
# three programs. The version header is written at every build (only when
# `git describe` changes), so --version names the commit built.
set(RADISH_VERSION_HEADER
    ${PROJECT_BINARY_DIR}/generated/services/common/radish_version.h)
add_custom_target(radish_version_header
  COMMAND ${CMAKE_COMMAND} -DOUT=${RADISH_VERSION_HEADER}
    -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/version_header.cmake
  BYPRODUCTS ${RADISH_VERSION_HEADER}
  COMMENT "radish version header")
add_library(radish_program_flags STATIC program_flags.cc)
add_dependencies(radish_program_flags radish_version_header)
target_include_directories(radish_program_flags PRIVATE
  ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(radish_program_flags
  PUBLIC absl::status absl::strings
  PRIVATE absl::flags absl::flags_reflection absl::flat_hash_map)
