# Shared by the contract tests: real service processes on free loopback ports.
add_library(cellplan_test_support STATIC service_process.cc)
target_include_directories(cellplan_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_test_support PUBLIC cellplan_status cellplan_rpc proto)
