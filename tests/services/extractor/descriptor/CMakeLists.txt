add_subdirectory(mesh)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(moments)
# describe_test is added by the integration step
