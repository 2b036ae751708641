# radish: the thin command-line client.
add_executable(radish main.cc extractor_client.cc)
target_link_libraries(radish PRIVATE radish_proto radish_service_common
  absl::flags_parse absl::strings)
