# The client-side pieces of `cellplan` (task files, gen-task, plan.json, URScript): no sockets.
add_library(cellplan_client STATIC
  client/task_file.cc
  client/gen_task.cc
  client/plan_output.cc
)
target_include_directories(cellplan_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_client
  PUBLIC proto cellplan_status cellplan_kinematics Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

# `cellplan view`: the viewer page (its own folder).
add_subdirectory(client/view)

# The gateway's orchestration: RunPlan, a loop over the stages of plan/ (no sockets).
add_library(cellplan_gateway STATIC
  plan_orchestrator.cc
  request_limits.cc
  plan_scene.cc
  segment_call.cc
  plan/plan_context.cc
  plan/plan_input.cc
  plan/ik_stage.cc
  plan/tray_blockers.cc
  plan/candidates.cc
  plan/pick_graph.cc
  plan/linear_moves.cc
  plan/sequencer_stage.cc
  plan/connectivity_advisor.cc
  plan/first_segment.cc
  plan/segment_dispatcher.cc
  plan/trajectory_stream.cc
  plan/recovery.cc
  plan/world_state.cc
  plan/move_costs.cc
  plan/improve_loop.cc
)
target_include_directories(cellplan_gateway PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_gateway
  PUBLIC proto cellplan_status cellplan_limits cellplan_kinematics cellplan_concurrency Eigen3::Eigen
  PRIVATE cellplan_config cellplan_motion Threads::Threads)

# The same over cellplan::rpc clients, and the executable.
add_library(cellplan_gateway_rpc STATIC rpc_backends.cc)
target_include_directories(cellplan_gateway_rpc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellplan_gateway_rpc PUBLIC cellplan_gateway cellplan_rpc)

add_executable(cellplan-gateway main.cc)
target_link_libraries(cellplan-gateway PRIVATE cellplan_gateway_rpc cellplan_rpc CLI11::CLI11)

add_executable(cellplan client/main.cc
  client/cli/exit_status.cc
  client/cli/write_file.cc
  client/cli/curve_args.cc
  client/cli/plan_progress.cc
  client/cli/plan_command.cc
  client/cli/view_command.cc
  client/cli/gen_task_command.cc
  client/cli/keygen_command.cc
  client/cli/health_command.cc
)
target_link_libraries(cellplan PRIVATE
  cellplan_client cellplan_view cellplan_config cellplan_kinematics cellplan_rpc CLI11::CLI11
  nlohmann_json::nlohmann_json)
