hamon_add_test(kinematics SOURCES test_kinematics.cpp LABELS quick)
