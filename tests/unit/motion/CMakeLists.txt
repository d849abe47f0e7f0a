cellplan_add_test(motion_time_test LABEL unit SOURCES motion_time_test.cc LIBS cellplan_motion)
