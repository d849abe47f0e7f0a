add_executable(ik_bench ik_bench.cc)
target_link_libraries(ik_bench PRIVATE cellplan_kinematics benchmark::benchmark)
