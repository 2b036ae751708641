radish_add_test(descriptor_test SOURCES descriptor_test.cc LIBS radish_record)
radish_add_test(views_test SOURCES views_test.cc LIBS radish_record)
radish_add_test(profile_test SOURCES profile_test.cc LIBS radish_record)
# These check the record's poses and bounds against described meshes.
radish_add_test(poses_test SOURCES poses_test.cc LIBS radish_descriptor)
radish_add_test(value_bounds_test SOURCES value_bounds_test.cc LIBS radish_descriptor)
