# Test helpers: generated meshes, writers for every format, the shared data set.
add_library(radish_testing STATIC mesh_factory.cc mesh_writers.cc
  assimp_format_writers.cc shared_data.cc)
target_link_libraries(radish_testing PUBLIC radish_descriptor GTest::gtest
  PRIVATE ZLIB::ZLIB)
target_compile_definitions(radish_testing PUBLIC RADISH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Draco-compressed GLB files (libdraco's encoder), for the glTF reader's tests.
add_library(radish_testing_draco STATIC draco_glb_writer.cc)
target_link_libraries(radish_testing_draco PUBLIC radish_descriptor
  PRIVATE radish_testing draco::draco absl::strings)

# gRPC test helpers, for service and end-to-end tests.
add_library(radish_testing_grpc STATIC grpc_health.cc subprocess.cc)
target_link_libraries(radish_testing_grpc PUBLIC gRPC::grpc++ absl::statusor absl::strings)

# HTTP test helpers: a loopback GET and a reader of Prometheus' text format.
add_library(radish_testing_http STATIC http_get.cc prometheus_text.cc)
target_link_libraries(radish_testing_http PUBLIC absl::statusor absl::strings)

# Pictures in tests: PNG bytes decoded as RGB (png_decode), radish's
# thumbnails found in a screenshot (thumbnail_cells).
add_library(radish_testing_png STATIC png_decode.cc thumbnail_cells.cc)
target_link_libraries(radish_testing_png PUBLIC absl::statusor
  PRIVATE radish_thumbnail PNG::PNG absl::strings)

# Screenshots of the CLI's HTML pages in headless Chromium (headless_chromium).
add_library(radish_testing_chromium STATIC headless_chromium.cc)
target_link_libraries(radish_testing_chromium PUBLIC absl::statusor GTest::gtest
  PRIVATE radish_testing_grpc absl::strings)

# Both services in process on loopback, for CLI command tests.
add_library(radish_testing_services STATIC in_process_services.cc)
target_link_libraries(radish_testing_services
  PUBLIC radish_extractor_service radish_index_service gRPC::grpc++)
