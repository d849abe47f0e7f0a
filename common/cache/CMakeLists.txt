# Header-only: the bounded LRU cache shared by the services.
add_library(cellplan_cache INTERFACE)
target_include_directories(cellplan_cache INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_cache INTERFACE Threads::Threads)
