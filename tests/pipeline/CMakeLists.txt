hamon_add_test(pipeline SOURCES test_tracking_loop.cpp)
