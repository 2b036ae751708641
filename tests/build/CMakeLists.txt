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

# The index service and the CLI link no mesh or graphics library (issue 19:
# the record library, services/extractor/descriptor/record, carries what they
# need). The extractor's line, which must have them all, proves the parse.
if(Python3_FOUND)
  set(forbid "")
  set(require "")
  foreach(lib OpenMesh EGL OpenGL png)
    list(APPEND forbid --forbid ${lib})
    list(APPEND require --require ${lib})
  endforeach()
  list(APPEND forbid --forbid libGL)  # libGL, libGLX, libGLdispatch
  foreach(program radish-index radish)
    add_test(NAME ${program}_links_no_graphics
      COMMAND ${Python3_EXECUTABLE}
        ${CMAKE_CURRENT_SOURCE_DIR}/link_libraries_check.py
        --build_dir ${PROJECT_BINARY_DIR} --target ${program} ${forbid})
    set_tests_properties(${program}_links_no_graphics PROPERTIES LABELS unit)
  endforeach()
  add_test(NAME radish-extractor_links_graphics
    COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/link_libraries_check.py
      --build_dir ${PROJECT_BINARY_DIR} --target radish-extractor ${require})
  set_tests_properties(radish-extractor_links_graphics PROPERTIES LABELS unit)
endif()

if(Python3_FOUND)
  add_test(NAME include_guards
    COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/include_guards_check.py
      --source_root ${PROJECT_SOURCE_DIR})
  set_tests_properties(include_guards PROPERTIES LABELS unit)
endif()
