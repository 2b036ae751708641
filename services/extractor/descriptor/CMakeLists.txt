# radish_descriptor: mesh -> descriptor. Plain C++: no gRPC, no protobuf.
add_library(radish_descriptor STATIC describe.cc descriptor.cc poses.cc
  value_bounds.cc)
target_link_libraries(radish_descriptor
  PUBLIC absl::status absl::statusor absl::strings absl::time
  PRIVATE OpenMeshCore Eigen3::Eigen OpenGL::EGL OpenGL::OpenGL PNG::PNG)
add_subdirectory(mesh)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(moments)
# The paper's baseline descriptors: their own target, radish_baselines.
add_subdirectory(baselines)
# radish_descriptor_kinds: every descriptor (the hybrid and the baselines)
# behind one interface and registry, descriptor_kind.h.
add_library(radish_descriptor_kinds STATIC descriptor_kind.cc hybrid_kind.cc)
target_link_libraries(radish_descriptor_kinds
  PUBLIC radish_descriptor radish_baselines absl::status absl::statusor
  absl::strings)
