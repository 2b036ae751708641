# radish_service_common: what every gRPC service shares.
add_library(radish_service_common STATIC status_to_grpc.cc server_main.cc
  worker_pool.cc)
target_link_libraries(radish_service_common
  PUBLIC gRPC::grpc++ absl::status absl::flags absl::flags_usage spdlog::spdlog
  PRIVATE gRPC::grpc++_reflection absl::strings)

# Descriptor messages <-> the descriptor library's types, for every service
# and client that handles descriptors.
add_library(radish_descriptor_convert STATIC descriptor_convert.cc)
target_link_libraries(radish_descriptor_convert PUBLIC radish_descriptor radish_proto)
