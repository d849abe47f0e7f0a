cellplan_add_test(task_pool_test LABEL unit SOURCES task_pool_test.cc LIBS cellplan_concurrency)
