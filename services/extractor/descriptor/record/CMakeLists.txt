# radish_record: the descriptor record and its layout (params, identity key,
# alignment names, view order, cube cells, Zernike order, poses, value
# bounds). No mesh code, no graphics: the index service, the converters and
# the CLI depend on it without linking OpenMesh, EGL, GL or libpng.
add_library(radish_record STATIC
  alignment.cc
  cube_cells.cc
  descriptor.cc
  poses.cc
  profile.cc
  value_bounds.cc
  views.cc)
target_link_libraries(radish_record
  PUBLIC absl::status absl::statusor absl::strings
  PRIVATE absl::str_format)
