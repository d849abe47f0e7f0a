cellplan_add_test(path_planner_test LABEL unit SOURCES planner_test.cc LIBS cellplan_path)
