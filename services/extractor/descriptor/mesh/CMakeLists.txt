# Mesh input: the format table (reader.cc), content sniffing, the OpenMesh
# importer for OFF/PLY and radish's own OBJ and STL readers.
target_sources(radish_descriptor PRIVATE
  mesh.cc
  obj_reader.cc
  openmesh_reader.cc
  reader.cc
  sniff.cc
  stl_reader.cc)
target_link_libraries(radish_descriptor PRIVATE absl::flat_hash_map)
