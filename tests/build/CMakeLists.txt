# Checks of the build itself.

# clang's thread-safety analysis over every translation unit of index/,
# services/ and clients/ (gcc ignores the ABSL_GUARDED_BY family), when
# clang++ is installed (deploy/setup.sh installs it).
find_program(RADISH_CLANGXX clang++)
find_package(Python3 COMPONENTS Interpreter)
if(RADISH_CLANGXX AND Python3_FOUND)
  add_test(NAME clang_thread_safety
    COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/clang_thread_safety.py
      --clang ${RADISH_CLANGXX}
      --compile_commands ${PROJECT_BINARY_DIR}/compile_commands.json
      --source_root ${PROJECT_SOURCE_DIR}
      --jobs 2
      --known_failing ${CMAKE_CURRENT_SOURCE_DIR}/thread_safety_known_failing.txt)
  set_tests_properties(clang_thread_safety PROPERTIES TIMEOUT 900
    LABELS slow)
else()
  message(STATUS "clang++ not found: the thread-safety check is not registered")
endif()
