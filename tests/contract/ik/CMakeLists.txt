cellplan_add_test(ik_contract_test LABEL contract
  SOURCES ik_contract_test.cc
  LIBS cellplan_rpc cellplan_config cellplan_kinematics cellplan_test_support)
add_dependencies(ik_contract_test cellplan-ik)
cellplan_add_test(ik_limits_contract_test LABEL contract
  SOURCES ik_limits_contract_test.cc
  LIBS cellplan_rpc cellplan_config cellplan_kinematics cellplan_test_support)
add_dependencies(ik_limits_contract_test cellplan-ik)
