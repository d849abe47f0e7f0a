cellplan_add_test(kinematics_ik_test LABEL unit SOURCES ik_test.cc LIBS cellplan_kinematics)
cellplan_add_test(kinematics_proto_test LABEL unit SOURCES robot_proto_test.cc LIBS cellplan_kinematics)
cellplan_add_test(kinematics_chain_test LABEL unit SOURCES chain_test.cc
  LIBS cellplan_kinematics cellplan_config)
