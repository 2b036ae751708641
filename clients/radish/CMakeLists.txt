find_package(nlohmann_json 3 CONFIG REQUIRED)

# radish_cli_json: the one JSON writer of the CLI and its result files.
add_library(radish_cli_json STATIC json_line.cc)
target_link_libraries(radish_cli_json PUBLIC nlohmann_json::nlohmann_json)

add_subdirectory(eval)

# radish_cli_html: text for the self-contained HTML pages the CLI writes.
add_library(radish_cli_html STATIC html/html_text.cc html/query_page.cc)
target_link_libraries(radish_cli_html PRIVATE absl::strings absl::str_format)

# radish_eval_report: the page of `radish eval --html` (html/eval_report.h);
# no service: thumbnails come from a callback.
add_library(radish_eval_report STATIC html/eval_report.cc)
target_link_libraries(radish_eval_report PUBLIC radish_eval radish_cli_html
  absl::status absl::statusor absl::strings absl::str_format absl::flat_hash_map)

# radish_cli: the commands of the CLI, one file each (commands.h), over
# options structs (options.h) and an injected output stream; no flags.
add_library(radish_cli STATIC
  cli_common.cc descriptor_choice.cc profile.cc ingest_pipeline.cc ingest_report.cc
  extractor_client.cc index_client.cc rpc_channel.cc bearer_token_interceptor.cc
  delete_command.cc describe_command.cc eval_command.cc ingest_command.cc
  plot_command.cc query_command.cc render_command.cc stats_command.cc
  list_command.cc export_command.cc import_command.cc export_format.cc
  ingest_tags.cc query_page_recorder.cc stored_thumbnail.cc)
target_link_libraries(radish_cli PUBLIC radish_proto radish_service_common
  absl::status absl::statusor absl::strings absl::str_format
  absl::flat_hash_map absl::synchronization radish_eval radish_cli_json
  radish_record radish_descriptor_convert radish_cli_html
  radish_eval_report)

# radish_cli_flags: every flag of the CLI (cli_flags.cc) and the help that
# shows them (help.cc). OBJECT, so every flag registers in whatever links it
# (a static archive would drop cli_flags.o from a test that calls only help).
add_library(radish_cli_flags OBJECT cli_flags.cc help.cc)
target_link_libraries(radish_cli_flags PUBLIC radish_cli radish_program_flags
  absl::flags absl::strings)

# radish: the thin command-line client: flags, help and dispatch.
add_executable(radish main.cc)
target_link_libraries(radish PRIVATE radish_cli_flags absl::flags
  absl::flags_parse)
