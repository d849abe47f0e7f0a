add_library(cellplan_config STATIC cell_file.cc scene.cc sphere_file.cc urdf_robot.cc)
target_include_directories(cellplan_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_config
  PUBLIC proto cellplan_status
  PRIVATE cellplan_collision cellplan_kinematics yaml-cpp urdfdom::urdfdom_model)
