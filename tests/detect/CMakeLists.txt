if(TARGET hamon::opencv)
  # The LINEMOD verifier needs OpenCV's rgbd module (opencv-contrib).
  hamon_add_test(detect SOURCES test_single_image.cpp test_background.cpp test_linemod.cpp LIBS hamon::opencv)
else()
  hamon_add_test(detect SOURCES test_single_image.cpp test_background.cpp)
endif()
