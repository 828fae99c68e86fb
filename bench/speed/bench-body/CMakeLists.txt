# One program for the body models of issue 3 (seed 5.3.1.1-5.3.1.2): kinematics,
# skinning, per-part SDFs and rendering, all on body::Human10. Eigen only.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
hamon_add_app(bench-body SOURCES main.cpp LIBS CLI11::CLI11 nlohmann_json::nlohmann_json DIR bench)
