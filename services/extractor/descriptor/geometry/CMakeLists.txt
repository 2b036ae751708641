# Normalisation, pose, global histogram and local gray values (SPEC §1.2-1.5).
target_sources(radish_descriptor PRIVATE
  local_centres.cc
  min_enclosing_ball.cc
  pose_align.cc
  cube_radial_histogram.cc
  harmonic_shells.cc
  radial_histogram.cc)
