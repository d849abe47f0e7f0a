# A program printing a markdown table (not a ctest test): ./build-*/bin/path_bench
add_executable(path_bench path_bench.cc)
target_link_libraries(path_bench PRIVATE cellplan_path cellplan_collision cellplan_kinematics
  cellplan_config cellplan_motion)
target_compile_definitions(path_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
