cellplan_add_test(kinematics_ik_test LABEL unit SOURCES ik_test.cc LIBS cellplan_kinematics)
