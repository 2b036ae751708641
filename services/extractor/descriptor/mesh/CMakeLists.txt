# radish_mesh: mesh input. The format table (reader.cc), content sniffing,
# the OpenMesh importer for PLY and radish's own OBJ, OFF and STL readers.
add_library(radish_mesh STATIC
  mesh.cc
  obj_reader.cc
  off_reader.cc
  openmesh_headers.cc
  openmesh_reader.cc
  reader.cc
  sniff.cc
  stl_reader.cc)
target_link_libraries(radish_mesh
  PUBLIC radish_record absl::status absl::statusor absl::strings absl::time
  PRIVATE OpenMeshCore absl::flat_hash_map absl::str_format spdlog::spdlog)
