# One target builds the generated code once for every service, client and test.
set(CELLPLAN_PROTOS
  cellplan/v1/types.proto
  cellplan/v1/rpc.proto
  cellplan/v1/health.proto
  cellplan/v1/ik.proto
  cellplan/v1/sequencing.proto
  cellplan/v1/path.proto
  cellplan/v1/gateway.proto
)
add_library(proto STATIC ${CELLPLAN_PROTOS})
protobuf_generate(TARGET proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(proto PUBLIC protobuf::libprotobuf)
set_target_properties(proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(proto PRIVATE -w)
