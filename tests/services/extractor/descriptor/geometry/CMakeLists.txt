# Geometry unit tests (spec §1.2-1.5).
radish_add_test(min_enclosing_ball_test SOURCES min_enclosing_ball_test.cc LIBS radish_descriptor)
radish_add_test(pose_align_test SOURCES pose_align_test.cc LIBS radish_descriptor)
radish_add_test(radial_histogram_test SOURCES radial_histogram_test.cc LIBS radish_descriptor)
radish_add_test(local_centres_test SOURCES local_centres_test.cc LIBS radish_descriptor)
radish_add_test(harmonic_shells_test SOURCES harmonic_shells_test.cc LIBS radish_descriptor)
radish_add_test(cube_radial_histogram_test SOURCES cube_radial_histogram_test.cc LIBS radish_descriptor)
