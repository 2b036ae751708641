# radish_index: the index library (storage, normalisers, search). No gRPC,
# no protobuf: services/index wraps it.
add_library(radish_index STATIC
  backend/local_backend.cc
  background_task.cc
  context_weights.cc
  descriptor_record.cc
  distance/byte_codes.cc
  distance/metric.cc
  distance/normaliser.cc
  storage/crc32c.cc
  storage/log_format.cc
  storage/log_reader.cc
  storage/log_salvage.cc
  storage/log_store.cc
  storage/log_store_compaction.cc
  storage/log_store_recovery.cc
  storage/log_store_write.cc
  storage/log_verify.cc
  storage/mem_file_env.cc
  storage/memory_store.cc
  storage/posix_file_env.cc
  storage/store_content.cc
  search/context.cc
  search/context_cache.cc
  search/exhaustive.cc
  search/factory.cc
  search/flann_prefilter.cc
  search/orbit_ranks.cc
  search/pivot_blocks.cc
  search/pose_group.cc
  search/pose_rank.cc
  search/rerank.cc
  search/search_allocator.cc
  search/huge_page_array.cc
  search/neighbour_walk.cc
  search/spare_threads.cc
  search/row_table.cc
  search/weighting.cc
  index.cc
  index_bulk_load.cc
  index_impl.cc
  index_profile.cc
  index_search.cc
  ranker.cc
)
# -fopenmp-simd honours `omp simd` reductions (distance kernels) without
# linking an OpenMP runtime.
target_compile_options(radish_index PRIVATE -fopenmp-simd)
# FLANN's C++ headers call LZ4 (index serialisation), hence lz4 at link time.
target_link_libraries(radish_index
  PUBLIC
    absl::status absl::statusor absl::strings absl::str_format
    absl::synchronization absl::flat_hash_map absl::flat_hash_set
    absl::btree absl::function_ref absl::span Threads::Threads
  PRIVATE
    flann::flann_cpp lz4)
