cellplan_add_test(rpc_envelope_test LABEL unit
  SOURCES envelope_test.cc endpoints_test.cc
  LIBS cellplan_rpc)
cellplan_add_test(rpc_client_server_test LABEL unit
  SOURCES client_server_test.cc
  LIBS cellplan_rpc)
