# cellplan_path: the socket-free planner library; cellplan-path: the service executable.
add_library(cellplan_path STATIC
  lib/dense_validator.cc
  lib/roadmap.cc
  lib/estimate_cache.cc
  lib/move_estimator.cc
  lib/ompl_joint_space.cc
  lib/rrt_connect.cc
  lib/smoothing.cc
  lib/bump_detour.cc
  lib/blended_path.cc
  lib/path_velocity.cc
  lib/time_parameterization.cc
  lib/query_world.cc
  lib/segment_planner.cc
  lib/linear_move.cc
  lib/cache_dir.cc
  lib/path_service.cc
  lib/task_seeds.cc
)
target_include_directories(cellplan_path PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_path
  PUBLIC proto cellplan_status cellplan_limits cellplan_motion cellplan_cache cellplan_collision Eigen3::Eigen
         Threads::Threads
  PRIVATE cellplan_kinematics cellplan_collision cellplan_concurrency cellplan_config ompl_iface
          spdlog::spdlog)

add_executable(cellplan-path main.cc)
target_link_libraries(cellplan-path PRIVATE cellplan_path cellplan_rpc cellplan_config CLI11::CLI11
  spdlog::spdlog)
