# A program printing markdown tables (not a ctest test): ./build-*/bin/workflow_bench [--quick]
# [--gateway ENDPOINT]. Without --gateway it starts the real processes via deploy/launch.sh.
add_executable(workflow_bench workflow_bench.cc)
target_link_libraries(workflow_bench PRIVATE cellplan_client cellplan_config cellplan_rpc
  cellplan_status cellplan_test_support CLI11::CLI11)
target_compile_definitions(workflow_bench PRIVATE
  CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CELLPLAN_BIN_DIR="$<TARGET_FILE_DIR:cellplan-gateway>")
