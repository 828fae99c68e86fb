hamon_add_test(optim SOURCES test_bfgs.cpp LABELS quick)
