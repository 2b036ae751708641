# radish_eval (clients/radish/eval/): one binary per unit.
radish_add_test(radish_eval_cla_test SOURCES eval/cla_test.cc LIBS radish_eval)
radish_add_test(radish_eval_distance_matrix_test SOURCES eval/distance_matrix_test.cc
  LIBS radish_eval)
radish_add_test(radish_eval_metrics_test SOURCES eval/metrics_test.cc LIBS radish_eval)
radish_add_test(radish_eval_pr_plot_test SOURCES eval/pr_plot_test.cc LIBS radish_eval)
radish_add_test(radish_eval_results_json_test SOURCES eval/results_json_test.cc
  LIBS radish_eval)
radish_add_test(radish_eval_baselines_test SOURCES eval/baselines_test.cc LIBS radish_eval)
radish_add_test(radish_eval_worst_queries_test SOURCES eval/worst_queries_test.cc
  LIBS radish_eval)
radish_add_test(radish_eval_results_table_test SOURCES eval/results_table_test.cc
  LIBS radish_eval)

# The eval and plot subcommands run as a user runs them.
radish_add_test(radish_eval_command_test SOURCES eval_command_test.cc
  LIBS radish_eval radish_testing_grpc)
target_compile_definitions(radish_eval_command_test PRIVATE
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(radish_eval_command_test radish)

# --log_level on the CLI.
radish_add_test(radish_log_level_flag_test SOURCES log_level_flag_test.cc
  LIBS radish_testing_grpc)
target_compile_definitions(radish_log_level_flag_test PRIVATE
  RADISH_CLI_BIN="$<TARGET_FILE:radish>")
add_dependencies(radish_log_level_flag_test radish)

# Escaping and data: URIs of the CLI's HTML pages.
radish_add_test(radish_html_text_test SOURCES html/html_text_test.cc LIBS radish_cli_html)
# The page of `radish eval --html`, from given inputs.
radish_add_test(radish_eval_report_test SOURCES html/eval_report_test.cc
  LIBS radish_eval_report)

# The query page's HTML: cards, escaping, placeholders, self-contained.
radish_add_test(radish_query_page_test SOURCES html/query_page_test.cc
  LIBS radish_cli_html)

# The CLI's one JSON writer.
radish_add_test(radish_json_line_test SOURCES json_line_test.cc LIBS radish_cli_json)

# The commands of radish_cli against the real services, in process.
radish_add_test(radish_commands_test SOURCES commands_test.cc
  LIBS radish_cli radish_testing_services)

# radish query --html against the real services, in process: the page, and
# (slow: a browser starts) what headless Chromium draws of it.
radish_add_test(radish_query_html_test SOURCES query_html_test.cc
  LIBS radish_cli radish_testing_services)
radish_add_test(radish_render_thumbnail_test SOURCES render_thumbnail_test.cc
  LIBS radish_cli radish_testing_services radish_testing_png)
# radish eval --html against the real services: thumbnails of the worst
# queries from their stored files, and the page in headless Chromium.
radish_add_test(radish_eval_page_test SOURCES eval_page_test.cc
  LIBS radish_cli radish_testing_services radish_testing_chromium
  radish_testing_png)
radish_add_test(radish_query_page_screenshot_test
  SOURCES query_page_screenshot_test.cc
  LIBS radish_cli radish_testing_services radish_testing_chromium
  radish_testing_png)

# The CLI's help: short overview, per-command flags, every flag covered.
radish_add_test(radish_help_test SOURCES help_test.cc LIBS radish_cli_flags)

# IndexClient against the real IndexService, in process: error reasons.
radish_add_test(radish_index_client_test SOURCES index_client_test.cc
  LIBS radish_cli radish_index_service)
