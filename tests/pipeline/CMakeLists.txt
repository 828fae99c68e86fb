# The tracking loop is Eigen only; the detection and identification loops need OpenCV.
if(NOT TARGET hamon::opencv)
  message(STATUS "hamon: pipeline detection/identification tests need OpenCV; only the tracking loop is tested")
  hamon_add_test(pipeline SOURCES test_tracking_loop.cpp test_forest_orientation.cpp TIMEOUT 1800)
  return()
endif()
set(_libs hamon::opencv)
if(TARGET hamon::pcl)
  list(APPEND _libs hamon::pcl)  # the table-top watcher of the activity monitor
endif()
# TIMEOUT: under ASan + UBSan this suite took 471 s on one 2-core VM and
# 803 s on another (idle, next to test_track, built with g++), so the default
# 600 s is too little. COST: 543 s under ASan + UBSan (clang++, session 17),
# the longest suite, so CTest starts it first.
hamon_add_test(pipeline
  SOURCES test_tracking_loop.cpp test_forest_orientation.cpp test_detection_loop.cpp test_identification_loop.cpp test_activity_monitor.cpp
  LIBS ${_libs} TIMEOUT 1800 COST 543)
# The face networks (scripts/setup.d/face-models.sh); the face test skips when absent.
target_compile_definitions(test_pipeline PRIVATE
  HAMON_FACE_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/cache/face-api")
