cellplan_add_test(view_data_test LABEL unit
  SOURCES view_data_test.cc
  LIBS cellplan_view cellplan_client cellplan_config cellplan_kinematics nlohmann_json::nlohmann_json)
