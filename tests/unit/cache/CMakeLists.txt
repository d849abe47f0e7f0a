cellplan_add_test(lru_cache_test LABEL unit SOURCES lru_cache_test.cc LIBS cellplan_cache)
