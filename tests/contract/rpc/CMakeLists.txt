# Test-only protobuf messages for the echo server (kept out of proto/: not product contract).
add_library(cellplan_echo_proto STATIC echo.proto)
protobuf_generate(TARGET cellplan_echo_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(cellplan_echo_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(cellplan_echo_proto PUBLIC protobuf::libprotobuf)
target_compile_options(cellplan_echo_proto PRIVATE -w)

add_executable(cellplan-echo-server echo_server.cc)
target_link_libraries(cellplan-echo-server PRIVATE cellplan_rpc cellplan_echo_proto)

cellplan_add_test(rpc_contract_test LABEL contract
  SOURCES rpc_contract_test.cc
  LIBS cellplan_rpc cellplan_echo_proto cellplan_test_support)
add_dependencies(rpc_contract_test cellplan-echo-server)
cellplan_add_test(curve_contract_test LABEL contract
  SOURCES curve_contract_test.cc
  LIBS cellplan_rpc cellplan_echo_proto cellplan_test_support)
add_dependencies(curve_contract_test cellplan-echo-server)
