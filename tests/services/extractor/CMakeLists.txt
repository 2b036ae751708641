radish_add_test(extractor_service_test SOURCES extractor_service_test.cc
  LIBS radish_extractor_service radish_testing_grpc)
radish_add_test(extractor_binary_test SOURCES extractor_binary_test.cc
  LIBS radish_proto radish_testing_grpc)
target_compile_definitions(extractor_binary_test PRIVATE
  RADISH_EXTRACTOR_BIN="$<TARGET_FILE:radish-extractor>")
add_dependencies(extractor_binary_test radish-extractor)
