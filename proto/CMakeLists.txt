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
