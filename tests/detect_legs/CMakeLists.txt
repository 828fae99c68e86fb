find_package(BZip2 REQUIRED)
hamon_add_test(detect_legs SOURCES test_rosbag.cpp test_legs.cpp LIBS BZip2::BZip2 LABELS quick)
