# ik_bench: closed-form IK, SolveIk, one collision check vs the demo cell, SolveWorkpieces (40
# demo workpieces) in-process and over the RPC socket.
add_executable(ik_bench ik_bench.cc solve_bench.cc)
target_link_libraries(ik_bench PRIVATE cellplan_ik_lib cellplan_config cellplan_collision
  cellplan_kinematics cellplan_rpc benchmark::benchmark)
target_compile_definitions(ik_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
