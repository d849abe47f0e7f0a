# A program printing markdown tables (not a ctest test): ./build-*/bin/workflow_bench [--quick]
# [--gateway ENDPOINT]. Without --gateway it starts the real processes via deploy/launch.sh.
add_executable(workflow_bench workflow_bench.cc)
target_link_libraries(workflow_bench PRIVATE cellplan_client cellplan_config cellplan_rpc
  cellplan_status cellplan_kinematics cellplan_motion cellplan_test_support CLI11::CLI11)
target_compile_definitions(workflow_bench PRIVATE
  CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CELLPLAN_BIN_DIR="$<TARGET_FILE_DIR:cellplan-gateway>")

# Bytes and scene hashing per plan with and without scenes: ./build-*/bin/scene_traffic_bench.
add_executable(scene_traffic_bench scene_traffic_bench.cc)
target_link_libraries(scene_traffic_bench PRIVATE cellplan_gateway_rpc cellplan_client
  cellplan_config cellplan_test_support CLI11::CLI11)
target_compile_definitions(scene_traffic_bench PRIVATE
  CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CELLPLAN_BIN_DIR="$<TARGET_FILE_DIR:cellplan-gateway>")
