add_library(cellplan_motion STATIC motion_time.cc)
target_include_directories(cellplan_motion PUBLIC ${PROJECT_SOURCE_DIR})
