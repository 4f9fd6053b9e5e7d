# Every *.proto here is compiled into busride_config_proto (package busride.config).
# Generated headers are included as "<name>.pb.h"; imports are written as "<name>.proto".
file(GLOB BUSRIDE_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.proto)
add_library(busride_config_proto STATIC ${BUSRIDE_PROTOS})
target_link_libraries(busride_config_proto PUBLIC protobuf::libprotobuf)
target_include_directories(busride_config_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET busride_config_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
