add_library(cellplan_limits STATIC budget_check.cc memory_budget.cc)
target_include_directories(cellplan_limits PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_limits PUBLIC cellplan_status)
