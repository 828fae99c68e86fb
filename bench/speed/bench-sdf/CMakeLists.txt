# SDF build and lookup speed; the 2D distance transform against OpenCV's.
if(TARGET hamon::opencv)
  find_package(CLI11 CONFIG REQUIRED)
  hamon_add_app(bench-sdf SOURCES main.cpp LIBS hamon::opencv CLI11::CLI11 DIR bench)
else()
  message(STATUS "hamon: bench-sdf disabled (needs hamon::opencv for the peer)")
endif()
