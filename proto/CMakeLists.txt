# Every proto/ubsrl/*.proto is compiled into one library. Imports are "ubsrl/x.proto",
# includes "ubsrl/x.pb.h".
file(GLOB proto_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ubsrl/*.proto)
if(proto_files)
  add_library(ubsrl_proto STATIC ${proto_files})
  protobuf_generate(TARGET ubsrl_proto LANGUAGE cpp
                    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                    PROTOC_OUT_DIR ${PROJECT_BINARY_DIR})
  target_include_directories(ubsrl_proto PUBLIC ${PROJECT_BINARY_DIR})
  target_link_libraries(ubsrl_proto PUBLIC protobuf::libprotobuf)
endif()

# The wire API (proto/ubsrl/v1/*.proto, package ubsrl.v1) with its gRPC service code.
file(GLOB proto_v1_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ubsrl/v1/*.proto)
add_library(ubsrl_proto_v1 STATIC ${proto_v1_files})
protobuf_generate(TARGET ubsrl_proto_v1 LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR})
protobuf_generate(TARGET ubsrl_proto_v1 LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR})
target_include_directories(ubsrl_proto_v1 PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(ubsrl_proto_v1 PUBLIC ubsrl_proto gRPC::grpc++ protobuf::libprotobuf)

# The client side of the standard gRPC health protocol (proto/health/health_probe.proto).
add_library(ubsrl_proto_health STATIC ${CMAKE_CURRENT_SOURCE_DIR}/health/health_probe.proto)
protobuf_generate(TARGET ubsrl_proto_health LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR})
protobuf_generate(TARGET ubsrl_proto_health LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR})
target_include_directories(ubsrl_proto_health PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(ubsrl_proto_health PUBLIC gRPC::grpc++ protobuf::libprotobuf)
