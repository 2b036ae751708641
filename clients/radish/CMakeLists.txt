find_package(nlohmann_json 3 CONFIG REQUIRED)

# radish_cli_json: the one JSON writer of the CLI and its result files.
add_library(radish_cli_json STATIC json_line.cc)
target_link_libraries(radish_cli_json PUBLIC nlohmann_json::nlohmann_json)

add_subdirectory(eval)

# radish: the thin command-line client, one file per subcommand.
add_executable(radish main.cc common_flags.cc extractor_client.cc rpc_channel.cc
  bearer_token_interceptor.cc
  index_client.cc describe_command.cc render_command.cc eval_command.cc
  plot_command.cc ingest_command.cc query_command.cc stats_command.cc
  delete_command.cc profile.cc descriptor_flag.cc)
target_link_libraries(radish PRIVATE radish_proto radish_service_common
  absl::flags_parse absl::strings absl::str_format
  absl::flat_hash_map radish_eval)
