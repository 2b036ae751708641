# radish_service_common: what every gRPC service shares.
add_library(radish_service_common STATIC status_to_grpc.cc server_main.cc)
target_link_libraries(radish_service_common
  PUBLIC gRPC::grpc++ absl::status absl::flags absl::flags_usage spdlog::spdlog
  PRIVATE gRPC::grpc++_reflection absl::strings)
