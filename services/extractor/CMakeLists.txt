# The extractor service: a thin gRPC adapter over radish_descriptor.
add_library(radish_extractor_service STATIC
  describer_pool.cc describe_request.cc extractor_service.cc extractor_metrics.cc)
target_link_libraries(radish_extractor_service
  PUBLIC radish_descriptor radish_descriptor_kinds radish_descriptor_convert radish_proto radish_service_common radish_thumbnail
  radish_service_metrics)

add_executable(radish-extractor main.cc)
target_link_libraries(radish-extractor PRIVATE radish_extractor_service radish_server_flags radish_program_flags
  absl::flags_parse spdlog::spdlog)
