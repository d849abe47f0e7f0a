cellplan_add_test(path_planner_test LABEL unit SOURCES planner_test.cc LIBS cellplan_path)
cellplan_add_test(path_service_test LABEL unit SOURCES service_test.cc
  LIBS cellplan_path cellplan_collision cellplan_kinematics cellplan_config)
cellplan_add_test(path_time_optimal_test LABEL unit SOURCES time_optimal_test.cc LIBS cellplan_path cellplan_motion)
