if(NOT TARGET hamon::pcl)
  message(STATUS "hamon: monitor tests need PCL; skipped")
  return()
endif()
# Two translation units: the PCL-free parts, and one PCL unit (PCL compiles slowly).
hamon_add_test(monitor SOURCES test_monitor_core.cpp test_monitor_pcl.cpp LIBS hamon::pcl)
