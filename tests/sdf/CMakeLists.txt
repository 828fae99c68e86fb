hamon_add_test(sdf SOURCES test_sdf_grid.cpp test_distance_transform_2d.cpp)
# The comparison with OpenCV is its own executable so that test_sdf stays Eigen-only.
if(TARGET hamon::opencv)
  hamon_add_test(sdf_opencv SOURCES test_distance_transform_opencv.cpp LIBS hamon::opencv LABELS quick)
endif()
