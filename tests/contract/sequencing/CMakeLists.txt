cellplan_add_test(sequencing_contract_test LABEL contract
  SOURCES sequencing_contract_test.cc
  LIBS cellplan_rpc nlohmann_json::nlohmann_json cellplan_test_support)
add_dependencies(sequencing_contract_test cellplan-seq)
cellplan_add_test(seq_limits_contract_test LABEL contract
  SOURCES seq_limits_contract_test.cc
  LIBS cellplan_rpc cellplan_test_support)
add_dependencies(seq_limits_contract_test cellplan-seq)
