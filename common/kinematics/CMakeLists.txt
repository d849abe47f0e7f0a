add_library(cellplan_kinematics STATIC
  robot_model.cc
  forward_kinematics.cc
  inverse_kinematics.cc
  robot_proto.cc
  ur_geometry.cc
  cartesian_line.cc
)
target_include_directories(cellplan_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_kinematics PUBLIC Eigen3::Eigen proto cellplan_status)
