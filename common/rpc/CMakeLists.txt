# cellplan_rpc: protobuf envelopes over ZeroMQ (ROUTER server, DEALER client, service main).
add_library(cellplan_rpc STATIC
  envelope.cc
  endpoints.cc
  server.cc
  client.cc
  service_main.cc
  curve.cc
)
target_include_directories(cellplan_rpc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_rpc
  PUBLIC proto cellplan_status cellplan_limits cppzmq Threads::Threads
  PRIVATE spdlog::spdlog CLI11::CLI11)
