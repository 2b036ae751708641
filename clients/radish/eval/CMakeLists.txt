# radish_eval: retrieval evaluation under the Princeton Shape Benchmark
# conventions (spec §4): class files, distance matrices, metrics, PR plots and
# result files. Plain C++ and absl; no gRPC, so the index path and tests reuse it.
add_library(radish_eval STATIC cla.cc distance_matrix.cc metrics.cc pr_plot.cc results_json.cc
  results_table.cc worst_queries.cc)
target_link_libraries(radish_eval PUBLIC absl::status absl::statusor absl::strings
  absl::str_format absl::flat_hash_map PRIVATE radish_cli_json)
