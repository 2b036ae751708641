# radish_mesh: mesh input. The format table (reader.cc), content sniffing,
# radish's own OBJ, OFF, PLY and STL readers (the OpenMesh importer for PLY
# stays as the benchmark's peer),
# tinygltf for glTF and assimp for COLLADA, 3MF, FBX, 3DS, .x and DXF.
# glTF's Draco compression: Debian's libdraco-dev (libdraco7 at run time).
find_package(draco CONFIG REQUIRED)
add_library(radish_mesh STATIC
  mesh.cc
  assimp_collada_check.cc
  assimp_reader.cc
  assimp_zip_check.cc
  gltf_draco.cc
  gltf_reader.cc
  gltf_scene.cc
  obj_reader.cc
  off_reader.cc
  openmesh_headers.cc
  openmesh_reader.cc
  ply_header.cc
  ply_reader.cc
  reader.cc
  sniff.cc
  stl_reader.cc)
target_link_libraries(radish_mesh
  PUBLIC radish_record absl::status absl::statusor absl::strings absl::time
  PRIVATE OpenMeshCore assimp::assimp absl::flat_hash_map absl::str_format
  spdlog::spdlog ZLIB::ZLIB draco::draco)
# glTF: tinygltf 2.7 is header-only (Debian's libtinygltf-dev, with
# nlohmann-json3-dev); gltf_reader.cc compiles its implementation, so the
# shared library the package also ships is not linked.
find_path(RADISH_TINYGLTF_INCLUDE_DIR tiny_gltf.h)
find_path(RADISH_NLOHMANN_JSON_INCLUDE_DIR nlohmann/json.hpp)
if(NOT RADISH_TINYGLTF_INCLUDE_DIR OR NOT RADISH_NLOHMANN_JSON_INCLUDE_DIR)
  message(FATAL_ERROR "tiny_gltf.h or nlohmann/json.hpp not found: install "
                      "libtinygltf-dev and nlohmann-json3-dev (deploy/setup.sh)")
endif()
target_include_directories(radish_mesh SYSTEM PRIVATE
  ${RADISH_TINYGLTF_INCLUDE_DIR} ${RADISH_NLOHMANN_JSON_INCLUDE_DIR})
