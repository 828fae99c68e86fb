# hamon's BFGS against LBFGS++ (Debian liblbfgspp-dev, header-only under /usr/include).
find_package(CLI11 CONFIG REQUIRED)
find_path(HAMON_LBFGSPP_INCLUDE_DIR LBFGS.h)
if(HAMON_LBFGSPP_INCLUDE_DIR)
  hamon_add_app(bench-optim SOURCES main.cpp LIBS CLI11::CLI11 DIR bench)  # Eigen only: the tracker energy of a rendered frame
  target_include_directories(bench-optim PRIVATE ${HAMON_LBFGSPP_INCLUDE_DIR})
else()
  message(STATUS "hamon: bench-optim disabled (LBFGS++ not found)")
endif()
