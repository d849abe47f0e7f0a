# The client-side pieces of `cellplan` (task files, gen-task, plan.json, URScript): no sockets.
add_library(cellplan_client STATIC
  client/task_file.cc
  client/gen_task.cc
  client/plan_output.cc
)
target_include_directories(cellplan_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_client
  PUBLIC proto cellplan_status Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
