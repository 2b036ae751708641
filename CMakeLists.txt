cmake_minimum_required(VERSION 3.25)
project(radish VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RADISH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RADISH_BUILD_BENCH "Build the benchmarks under tests/bench" ON)
set(RADISH_SANITIZE "" CACHE STRING
    "Sanitizers to build with, e.g. address,undefined or thread")
option(RADISH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
option(RADISH_WERROR "Treat warnings in radish's own targets as errors (CI)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings belong to radish's own targets (radish_link_warnings at the end),
# not to generated code.
add_library(radish_warnings INTERFACE)
target_compile_options(radish_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
  $<$<BOOL:${RADISH_WERROR}>:-Werror>)

# Links radish_warnings into every library and program defined under `dir`
# (recursively) but the targets in `skip`.
function(radish_link_warnings dir skip)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(NOT t IN_LIST skip AND type MATCHES
       "^(STATIC_LIBRARY|SHARED_LIBRARY|OBJECT_LIBRARY|MODULE_LIBRARY|EXECUTABLE)$")
      target_link_libraries(${t} PRIVATE radish_warnings)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    radish_link_warnings(${d} "${skip}")
  endforeach()
endfunction()
if(RADISH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RADISH_FUZZ needs clang: CC=clang CXX=clang++ cmake ...")
  endif()
  if(NOT RADISH_SANITIZE)
    set(RADISH_SANITIZE address,undefined)
  endif()
  # Coverage feedback for libFuzzer everywhere; a sanitizer report aborts.
  add_compile_options(-fsanitize=fuzzer-no-link -fno-sanitize-recover=all)
endif()
if(RADISH_SANITIZE)
  add_compile_options(-fsanitize=${RADISH_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${RADISH_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(assimp CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PNG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# Every include is rooted at the project: "services/extractor/descriptor/...".
include_directories(${PROJECT_SOURCE_DIR})

find_package(flann CONFIG REQUIRED)

add_subdirectory(proto)
add_subdirectory(index)
add_subdirectory(services)
add_subdirectory(clients)

# `cmake --install` puts the three programs in ${CMAKE_INSTALL_PREFIX}/bin
# (/usr/local/bin by default), where deploy/systemd and deploy/docker expect them.
include(GNUInstallDirs)
install(TARGETS radish-extractor radish-index radish
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(RADISH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(tests/fuzz)
endif()

# radish_proto is protoc's output.
radish_link_warnings(${PROJECT_SOURCE_DIR} "radish_proto")
