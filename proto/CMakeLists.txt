# radish_proto: the wire types (radish.v1), for services and clients only.
set(RADISH_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/radish/v1/descriptor.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/radish/v1/error_reason.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/radish/v1/item_error.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/radish/v1/extractor.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/radish/v1/index.proto)

find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
set(PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(PROTO_SRCS)
foreach(proto ${RADISH_PROTOS})
  get_filename_component(name ${proto} NAME_WE)
  set(base ${PROTO_OUT}/radish/v1/${name})
  list(APPEND PROTO_SRCS ${base}.pb.cc ${base}.grpc.pb.cc)
  add_custom_command(
    OUTPUT ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${PROTO_OUT} --grpc_out=${PROTO_OUT}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${proto}
    DEPENDS ${proto} ${RADISH_PROTOS}
    COMMENT "protoc ${name}.proto")
endforeach()

add_library(radish_proto STATIC ${PROTO_SRCS})
target_include_directories(radish_proto PUBLIC ${PROTO_OUT})
target_link_libraries(radish_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(radish_proto PRIVATE -w)
