cellplan_add_test(status_test LABEL unit SOURCES status_test.cc LIBS cellplan_status)
