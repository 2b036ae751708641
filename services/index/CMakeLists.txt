# The index service: a thin gRPC adapter over radish_index.
add_library(radish_index_service STATIC
  convert.cc import_reactor.cc index_service.cc insert_committer.cc index_metrics.cc
  record_bounds.cc
  record_options.cc
  record_poses.cc
  record_profile.cc
  search_query.cc
  tag_index.cc)
target_link_libraries(radish_index_service
  PUBLIC radish_index radish_descriptor_convert radish_proto radish_service_common
  radish_service_metrics radish_record
  PRIVATE absl::flat_hash_map absl::flat_hash_set absl::strings)

add_executable(radish-index main.cc)
target_link_libraries(radish-index PRIVATE radish_index_service radish_server_flags radish_program_flags
  absl::flags_parse spdlog::spdlog)
