add_library(cellplan_concurrency STATIC task_pool.cc)
target_include_directories(cellplan_concurrency PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_concurrency PUBLIC Threads::Threads)
