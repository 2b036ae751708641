include(GoogleTest)

# radish_add_test(NAME SOURCES... [LIBS ...]): one GoogleTest binary under CTest.
function(radish_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE radish_testing ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(testing)
add_subdirectory(services/extractor/descriptor)
add_subdirectory(services/extractor)
add_subdirectory(index)
add_subdirectory(clients)
add_subdirectory(e2e)
if(RADISH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
