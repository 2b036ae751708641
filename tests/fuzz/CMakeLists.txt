# Hostile-input targets for the mesh readers and the descriptor pipeline.
# Every build replays the committed inputs through corpus_driver.cc under
# CTest; -DRADISH_FUZZ=ON (clang) also builds the libFuzzer binaries.
add_library(radish_fuzz_checks STATIC fuzz_checks.cc)
target_link_libraries(radish_fuzz_checks PUBLIC radish_descriptor)

set(RADISH_FUZZ_TARGETS obj stl off ply read_mesh describe)
foreach(target ${RADISH_FUZZ_TARGETS})
  add_executable(${target}_corpus_test corpus_driver.cc ${target}_fuzzer.cc)
  target_link_libraries(${target}_corpus_test PRIVATE radish_fuzz_checks)
  add_test(NAME ${target}_fuzz_corpus
    COMMAND ${target}_corpus_test
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  set_tests_properties(${target}_fuzz_corpus PROPERTIES TIMEOUT 300 LABELS unit)

  if(RADISH_FUZZ)
    add_executable(${target}_fuzzer ${target}_fuzzer.cc)
    target_link_libraries(${target}_fuzzer PRIVATE radish_fuzz_checks)
    target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
