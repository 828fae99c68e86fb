if(NOT TARGET hamon::pcl)
  message(STATUS "hamon: monitor tests need PCL; skipped")
  return()
endif()
# Two translation units: the PCL-free parts, and one PCL unit (PCL compiles slowly).
hamon_add_test(monitor SOURCES test_monitor_core.cpp test_monitor_pcl.cpp test_monitor_action.cpp LIBS hamon::pcl)
if(HAMON_SANITIZE)
  # Under ASan Eigen stops trusting malloc's 16-byte alignment and offsets its
  # blocks, while the prebuilt PCL libraries free with plain free(): a
  # pcl::PointCloud resized inside libpcl_surface (ConvexHull) then crashes.
  # glibc's malloc is 16-byte aligned on x86-64, which is all Eigen needs here.
  target_compile_definitions(test_monitor PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
