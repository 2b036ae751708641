# The descriptor library, one target a layer (docs/architecture.md):
#   radish_record  <- radish_mesh <- radish_geometry
#                  <- radish_render (mesh) , radish_moments
#   radish_descriptor (describe.h: mesh -> record) over all of them.
# Plain C++: no gRPC, no protobuf.
add_subdirectory(record)
add_subdirectory(mesh)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(moments)

add_library(radish_descriptor STATIC describe.cc)
target_link_libraries(radish_descriptor
  PUBLIC radish_record radish_mesh radish_geometry radish_render
    radish_moments absl::status absl::statusor absl::strings absl::time)

# The paper's baseline descriptors: their own target, radish_baselines.
add_subdirectory(baselines)
# radish_descriptor_kinds: every descriptor (the hybrid and the baselines)
# behind one interface and registry, descriptor_kind.h.
add_library(radish_descriptor_kinds STATIC descriptor_kind.cc hybrid_kind.cc)
target_link_libraries(radish_descriptor_kinds
  PUBLIC radish_descriptor radish_baselines absl::status absl::statusor
  absl::strings)
