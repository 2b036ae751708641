radish_add_test(index_service_test SOURCES index_service_test.cc
  LIBS radish_index_service radish_testing_grpc)
radish_add_test(index_convert_test SOURCES convert_test.cc
  LIBS radish_index_service)
radish_add_test(index_binary_test SOURCES index_binary_test.cc
  LIBS radish_proto radish_descriptor_convert radish_testing_grpc)
target_compile_definitions(index_binary_test PRIVATE
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(index_binary_test radish-index)
