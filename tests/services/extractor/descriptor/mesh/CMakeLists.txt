# Mesh input (spec §1.1): format table, sniffing, every reader, shapes-dev.
radish_add_test(mesh_reader_test SOURCES reader_test.cc LIBS radish_descriptor spdlog::spdlog)
radish_add_test(mesh_reader_errors_test SOURCES reader_errors_test.cc LIBS radish_descriptor spdlog::spdlog)
radish_add_test(mesh_sniff_test SOURCES sniff_test.cc LIBS radish_descriptor)
radish_add_test(mesh_real_data_test SOURCES real_data_test.cc LIBS radish_descriptor)
radish_add_test(mesh_off_reader_test SOURCES off_reader_test.cc LIBS radish_descriptor spdlog::spdlog)
radish_add_test(mesh_gltf_reader_test SOURCES gltf_reader_test.cc LIBS radish_descriptor spdlog::spdlog)
radish_add_test(mesh_assimp_reader_test SOURCES assimp_reader_test.cc LIBS radish_descriptor spdlog::spdlog ZLIB::ZLIB)
radish_add_test(mesh_assimp_formats_test SOURCES assimp_formats_test.cc LIBS radish_descriptor radish_testing spdlog::spdlog)
