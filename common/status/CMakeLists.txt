add_library(cellplan_status STATIC status.cc)
target_include_directories(cellplan_status PUBLIC ${PROJECT_SOURCE_DIR})
