# A program printing a markdown table (not a ctest test): ./build-*/bin/path_bench
add_executable(path_bench path_bench.cc)
target_link_libraries(path_bench PRIVATE cellplan_path cellplan_collision cellplan_kinematics
  cellplan_config cellplan_motion spdlog::spdlog ompl_iface)
target_compile_definitions(path_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Free-space diagnostics of the demo cell (prints; not a test).
add_executable(path_diag path_diag.cc)
target_link_libraries(path_diag PRIVATE cellplan_path cellplan_collision cellplan_kinematics cellplan_config)
target_compile_definitions(path_diag PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The measured choice of roadmap planner: OMPL's PRM family against cellplan's own (prints a table).
add_executable(roadmap_choice_bench roadmap_choice_bench.cc)
target_link_libraries(roadmap_choice_bench PRIVATE cellplan_path cellplan_collision
  cellplan_kinematics cellplan_config ompl_iface)
target_compile_definitions(roadmap_choice_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# EstimateMoves batches with and without the cache between calls (Google Benchmark).
add_executable(estimate_moves_bench estimate_moves_bench.cc)
target_link_libraries(estimate_moves_bench PRIVATE cellplan_path cellplan_collision
  cellplan_kinematics cellplan_config benchmark::benchmark spdlog::spdlog)
target_compile_definitions(estimate_moves_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Blocked demo-cell transfers with and without the bump-detour search (prints a table).
add_executable(detour_bench detour_bench.cc)
target_link_libraries(detour_bench PRIVATE cellplan_path cellplan_collision cellplan_kinematics
  cellplan_config cellplan_motion spdlog::spdlog)
target_compile_definitions(detour_bench PRIVATE CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
