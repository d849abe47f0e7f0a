cellplan_add_test(compose_contract_test LABEL contract SOURCES compose_contract_test.cc
  LIBS cellplan_e2e_support cellplan_test_support yaml-cpp)
foreach(exe cellplan-ik cellplan-seq cellplan-path cellplan-gateway cellplan)
  if(TARGET ${exe})
    add_dependencies(compose_contract_test ${exe})
  endif()
endforeach()
