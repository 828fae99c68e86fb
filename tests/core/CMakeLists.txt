hamon_add_test(core SOURCES test_core.cpp LABELS quick)
