# cellplan_path: the socket-free planner library; cellplan-path: the service executable.
add_library(cellplan_path STATIC
  lib/dense_validator.cc
  lib/roadmap.cc
  lib/rrt_connect.cc
  lib/smoothing.cc
  lib/time_parameterization.cc
  lib/segment_planner.cc
)
target_include_directories(cellplan_path PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_path
  PUBLIC cellplan_status cellplan_motion Eigen3::Eigen Threads::Threads
  PRIVATE ompl_iface)
