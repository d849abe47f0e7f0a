cellplan_add_test(gateway_client_test LABEL unit
  SOURCES task_file_test.cc gen_task_test.cc plan_output_test.cc
  LIBS cellplan_client nlohmann_json::nlohmann_json)
cellplan_add_test(gateway_orchestrator_test LABEL unit
  SOURCES orchestrator_test.cc
  LIBS cellplan_gateway)
cellplan_add_test(gateway_request_limits_test LABEL unit
  SOURCES request_limits_test.cc
  LIBS cellplan_gateway)
