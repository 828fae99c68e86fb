find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
hamon_add_app(bench-body-kin SOURCES main.cpp LIBS CLI11::CLI11 nlohmann_json::nlohmann_json DIR bench)
