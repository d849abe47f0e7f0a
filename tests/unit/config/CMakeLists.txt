cellplan_add_test(cell_file_test LABEL unit SOURCES cell_file_test.cc sphere_file_test.cc
  LIBS cellplan_config cellplan_collision cellplan_kinematics)
