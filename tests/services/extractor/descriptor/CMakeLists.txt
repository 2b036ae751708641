add_subdirectory(record)
add_subdirectory(mesh)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(moments)
add_subdirectory(baselines)
radish_add_test(describe_test SOURCES describe_test.cc LIBS radish_descriptor)
radish_add_test(describe_egl_test SOURCES describe_egl_test.cc LIBS radish_descriptor
                NO_LEAK_CHECK)
radish_add_test(describe_poses_test SOURCES describe_poses_test.cc LIBS radish_descriptor)
radish_add_test(descriptor_kind_test SOURCES descriptor_kind_test.cc LIBS radish_descriptor_kinds)
radish_add_test(record_pose_permutations_test SOURCES record_pose_permutations_test.cc
                LIBS radish_descriptor)
