find_package(CLI11 CONFIG REQUIRED)
hamon_add_app(eval-action-stream SOURCES main.cpp LIBS hamon::hamon CLI11::CLI11 DIR bench)
