cellplan_add_test(gateway_client_test LABEL unit
  SOURCES task_file_test.cc gen_task_test.cc plan_output_test.cc plan_output_linear_test.cc
  LIBS cellplan_client nlohmann_json::nlohmann_json)
cellplan_add_test(gateway_orchestrator_test LABEL unit
  SOURCES orchestrator_test.cc
  LIBS cellplan_gateway)
# One test file per stage of gateway/plan/, over the fakes of tests/support/fake_backends.h.
cellplan_add_test(gateway_stage_test LABEL unit
  SOURCES
    plan/plan_input_test.cc
    plan/ik_stage_test.cc
    plan/candidates_test.cc
    plan/pick_graph_test.cc
    plan/sequencer_stage_test.cc
    plan/connectivity_advisor_test.cc
    plan/segment_dispatcher_test.cc
    plan/trajectory_stream_test.cc
    plan/recovery_test.cc
    plan/world_state_test.cc
    plan/linear_stream_test.cc
    plan/move_costs_test.cc
    plan/improve_loop_test.cc
    plan/tray_blockers_test.cc
  LIBS cellplan_gateway)
cellplan_add_test(gateway_request_limits_test LABEL unit
  SOURCES request_limits_test.cc
  LIBS cellplan_gateway)
cellplan_add_test(gateway_task_linear_test LABEL unit
  SOURCES task_linear_test.cc
  LIBS cellplan_client cellplan_gateway)
