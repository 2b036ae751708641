# Benchmarks: separate programs, outside ctest (style L7, F7).
add_library(radish_bench_util STATIC bench_util.cc)

add_executable(extract_bench extract_bench.cc)
target_link_libraries(extract_bench PRIVATE radish_descriptor radish_bench_util
  absl::flags_parse absl::strings)

# index_bench: the index against its exact scan and FAISS HNSW. FAISS is a
# benchmark-only dependency (Debian's libfaiss-dev ships only a static
# library, which needs OpenMP, BLAS and LAPACK): index_bench is built only
# where it is found.
find_path(RADISH_FAISS_INCLUDE_DIR faiss/IndexHNSW.h)
find_library(RADISH_FAISS_LIBRARY NAMES faiss)
find_package(OpenMP COMPONENTS CXX)
find_package(BLAS)
find_package(LAPACK)
if(RADISH_FAISS_INCLUDE_DIR AND RADISH_FAISS_LIBRARY AND OpenMP_CXX_FOUND
   AND BLAS_FOUND AND LAPACK_FOUND)
  add_executable(index_bench index_bench.cc)
  target_include_directories(index_bench SYSTEM PRIVATE ${RADISH_FAISS_INCLUDE_DIR})
  target_compile_definitions(index_bench PRIVATE RADISH_BENCH_HAVE_FAISS=1)
  target_link_libraries(index_bench PRIVATE
    radish_index radish_descriptor radish_bench_util absl::flags_parse absl::strings
    ${RADISH_FAISS_LIBRARY} OpenMP::OpenMP_CXX ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
  message(STATUS "index_bench: FAISS found (${RADISH_FAISS_LIBRARY})")
else()
  message(STATUS "index_bench: not built; FAISS (libfaiss-dev), OpenMP, BLAS "
                 "or LAPACK not found")
endif()

# ranking_compare: global vs per-query normalisation and the components alone
# on the dev set (docs/normalisation.md).
add_executable(ranking_compare ranking_compare.cc)
target_link_libraries(ranking_compare PRIVATE radish_index radish_descriptor radish_eval
  absl::flags_parse absl::strings)

# tolerant_compare: pose-tolerant matching (min over the cube's rotations) on
# the dev set (docs/retrieval.md).
add_executable(tolerant_compare tolerant_compare.cc)
target_link_libraries(tolerant_compare PRIVATE radish_descriptor radish_eval
  absl::flags_parse absl::strings)

# pose_agreement: permuted-view poses against rendered ones
# (services/extractor/descriptor/record/poses.h).
add_executable(pose_agreement pose_agreement.cc)
target_link_libraries(pose_agreement PRIVATE radish_descriptor radish_bench_util
  absl::flags_parse)

# baseline_compare: the paper's baseline descriptors (D2, SHELL, SECTOR,
# SPIDER) scored on the dev set (docs/baselines.md).
add_executable(baseline_compare baseline_compare.cc)
target_link_libraries(baseline_compare PRIVATE radish_baselines radish_eval
  radish_bench_util absl::flags_parse absl::strings)

# load_gen: 64 search and a few insert clients against a real radish-index
# over gRPC (docs/performance.md, Load).
add_executable(load_gen load_gen.cc)
target_link_libraries(load_gen PRIVATE radish_proto radish_descriptor_convert
  radish_testing_grpc radish_bench_util absl::flags_parse absl::strings)
target_compile_definitions(load_gen PRIVATE
  RADISH_INDEX_BIN="$<TARGET_FILE:radish-index>")
add_dependencies(load_gen radish-index)

# feature_dump: descriptor blocks as float32 matrices for fusion experiments
# (docs/retrieval.md).
add_executable(feature_dump feature_dump.cc)
target_link_libraries(feature_dump PRIVATE radish_descriptor absl::flags_parse absl::strings)

# mesh_read_bench: read time per format and reader over a folder of meshes
# (issues 22 and 20; docs/performance.md, Reading other formats).
add_executable(mesh_read_bench mesh_read_bench.cc)
target_link_libraries(mesh_read_bench PRIVATE radish_testing radish_bench_util
  absl::flags_parse absl::strings absl::str_format)

# plot_recall_qps.py: the recall-qps SVG of an index_bench --faiss run
# (docs/performance.md), on a made-up run.
find_program(RADISH_BENCH_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RADISH_BENCH_PYTHON)
  add_test(NAME plot_recall_qps_test
    COMMAND ${RADISH_BENCH_PYTHON} -m unittest -v plot_recall_qps_test
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(plot_recall_qps_test PROPERTIES TIMEOUT 60 LABELS unit)
endif()
