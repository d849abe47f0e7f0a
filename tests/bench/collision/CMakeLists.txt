add_executable(collision_bench collision_bench.cc)
target_link_libraries(collision_bench PRIVATE cellplan_collision cellplan_config cellplan_kinematics
  benchmark::benchmark)
target_compile_definitions(collision_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
