# Benchmark program (not a ctest test): prints markdown tables for tests/bench/REPORT.md.
add_executable(sequencing_bench sequencing_bench.cc)
target_link_libraries(sequencing_bench PRIVATE cellplan_sequencing cellplan_kinematics)
target_compile_definitions(sequencing_bench PRIVATE CELLPLAN_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  CELLPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
