# radish_baselines: the paper's baseline descriptors (D2, SHELL, SECTOR,
# SPIDER) on radish_descriptor's mesh and normalisation. Plain C++: no gRPC.
add_library(radish_baselines STATIC
  baseline.cc
  d2.cc
  d2_baseline.cc
  sector_baseline.cc
  shell_baseline.cc
  spider_baseline.cc
  shape_histograms.cc
  surface_sampler.cc)
target_link_libraries(radish_baselines
  PUBLIC radish_descriptor absl::status absl::statusor absl::strings
  PRIVATE Eigen3::Eigen)
