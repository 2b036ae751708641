include(GoogleTest)

# CTest labels, one a test: `slow` (the binaries below, with tests over
# ~10 s), else `e2e` (the real programs: tests/e2e, tests/deploy), else
# `unit` (in-process). `ctest -LE slow` is a quick round, `-L e2e` the
# programs. (One label each: gtest_discover_tests flattens a list of them.)
set(RADISH_SLOW_TESTS
  radish_index_prefilter_recall_test index_crash_test index_binary_test
  stack_e2e_test describe_poses_test describe_egl_test
  radish_query_page_screenshot_test radish_eval_page_test)

# The label of test binary `name`, defined in the current directory.
function(radish_test_labels name out)
  if(name IN_LIST RADISH_SLOW_TESTS)
    set(label slow)
  elseif(CMAKE_CURRENT_SOURCE_DIR MATCHES "/tests/(e2e|deploy)(/|$)")
    set(label e2e)
  else()
    set(label unit)
  endif()
  set(${out} ${label} PARENT_SCOPE)
endfunction()

# radish_add_test(NAME SOURCES... [LIBS ...] [NO_LEAK_CHECK]): one GoogleTest
# binary under CTest. NO_LEAK_CHECK turns LeakSanitizer off for it in
# AddressSanitizer builds (for leaks in system libraries it cannot attribute;
# say which in the test file).
function(radish_add_test name)
  cmake_parse_arguments(ARG "NO_LEAK_CHECK" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE radish_testing ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  radish_test_labels(${name} label)
  set(props TIMEOUT 600 LABELS ${label})
  if(ARG_NO_LEAK_CHECK AND RADISH_SANITIZE MATCHES "address")
    list(APPEND props ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(testing)
add_subdirectory(services/extractor/descriptor)
add_subdirectory(services/common)
add_subdirectory(services/extractor)
add_subdirectory(services/index)
add_subdirectory(index)
add_subdirectory(clients)
add_subdirectory(e2e)
add_subdirectory(deploy)
add_subdirectory(build)
if(RADISH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
