hamon_add_test(detect SOURCES test_single_image.cpp test_background.cpp)
