hamon_add_test(octree SOURCES test_octree.cpp LABELS quick)
