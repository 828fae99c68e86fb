find_package(CLI11 CONFIG REQUIRED)
hamon_add_app(hamon-train-parts SOURCES main.cpp LIBS CLI11::CLI11 DIR examples)
