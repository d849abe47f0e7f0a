cellplan_add_test(limits_test LABEL unit SOURCES budget_check_test.cc memory_budget_test.cc LIBS cellplan_limits)
