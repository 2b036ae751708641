radish_add_test(index_service_test SOURCES index_service_test.cc
  LIBS radish_index_service radish_testing_grpc)
radish_add_test(index_convert_test SOURCES convert_test.cc
  LIBS radish_index_service)
radish_add_test(index_binary_test SOURCES index_binary_test.cc
  LIBS radish_proto radish_descriptor_convert radish_testing_grpc)
target_compile_definitions(index_binary_test PRIVATE
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(index_binary_test radish-index)
radish_add_test(index_observability_test SOURCES index_observability_test.cc
  LIBS radish_proto radish_descriptor_convert radish_testing_grpc radish_testing_http)
target_compile_definitions(index_observability_test PRIVATE
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(index_observability_test radish-index)
radish_add_test(index_metrics_test SOURCES index_metrics_test.cc
  LIBS radish_index_service)
radish_add_test(index_limits_test SOURCES index_limits_test.cc
  LIBS radish_index_service radish_testing_grpc)
# The real binary killed, filled up, restarted, and given damaged or shared
# data directories (docs/testing.md).
foreach(t index_crash_test index_disk_full_test index_data_dir_test)
  radish_add_test(${t} SOURCES ${t}.cc
    LIBS radish_proto radish_descriptor_convert radish_testing_grpc)
  target_compile_definitions(${t} PRIVATE
    RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
  add_dependencies(${t} radish-index)
endforeach()
# Error reasons (ItemError.reason, status details) through the real gRPC path.
radish_add_test(index_error_reason_test SOURCES index_error_reason_test.cc
  LIBS radish_index_service)
radish_add_test(index_tag_index_test SOURCES tag_index_test.cc
  LIBS radish_index_service)
radish_add_test(index_import_test SOURCES index_import_test.cc
  LIBS radish_index_service radish_testing_grpc)
