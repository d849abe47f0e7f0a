# The logic of cellplan-ik, testable without sockets.
add_library(cellplan_ik_lib STATIC
  lib/model_cache.cc
  lib/solve_workpieces.cc
)
target_include_directories(cellplan_ik_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_ik_lib
  PUBLIC proto cellplan_kinematics cellplan_collision cellplan_status cellplan_limits cellplan_cache
  PRIVATE cellplan_config cellplan_concurrency)

add_executable(cellplan-ik main.cc)
target_link_libraries(cellplan-ik PRIVATE cellplan_ik_lib cellplan_rpc CLI11::CLI11)
