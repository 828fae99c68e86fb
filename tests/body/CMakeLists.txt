find_package(nlohmann_json REQUIRED)
hamon_add_test(body SOURCES test_human10.cpp test_makehuman.cpp test_motion.cpp LIBS nlohmann_json::nlohmann_json)

