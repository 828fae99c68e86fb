find_package(BZip2 REQUIRED)
# COST: 127 s under ASan + UBSan (clang++, session 17).
hamon_add_test(forest SOURCES test_forest.cpp test_depth_feature.cpp test_pcl_forest.cpp test_body_parts.cpp LIBS BZip2::BZip2 COST 127)
