# radish_geometry: normalisation, pose, the global histogram and the local
# gray values (spec §1.2-1.5), over radish_mesh.
add_library(radish_geometry STATIC
  cube_radial_histogram.cc
  harmonic_shells.cc
  local_centres.cc
  min_enclosing_ball.cc
  pose_align.cc
  radial_histogram.cc)
target_link_libraries(radish_geometry
  PUBLIC radish_mesh radish_record
  PRIVATE Eigen3::Eigen)
