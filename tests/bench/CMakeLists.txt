# Benchmarks: separate programs, outside ctest (STYLE: L7, F7).
add_executable(extract_bench extract_bench.cc)
target_link_libraries(extract_bench PRIVATE radish_descriptor absl::flags_parse absl::strings)
