cellplan_add_test(gateway_contract_test LABEL contract
  SOURCES gateway_contract_test.cc
  LIBS cellplan_rpc proto nlohmann_json::nlohmann_json cellplan_test_support
  TIMEOUT 60)
add_dependencies(gateway_contract_test cellplan-gateway cellplan)
