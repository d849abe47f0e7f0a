add_library(cellplan_motion STATIC motion_time.cc)
target_include_directories(cellplan_motion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_motion PUBLIC Eigen3::Eigen)
