# Shared by the contract and e2e tests and the workflow bench: real service processes on free
# loopback ports, waiting for a path service's roadmaps.
add_library(cellplan_test_support STATIC service_process.cc roadmap_wait.cc)
target_include_directories(cellplan_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_test_support PUBLIC cellplan_status cellplan_rpc proto)
