if(NOT TARGET hamon::opencv)
  message(STATUS "hamon: identify tests need OpenCV; skipped")
  return()
endif()
hamon_add_test(identify
  SOURCES test_face_nets.cpp test_face_pipeline.cpp test_face_database.cpp test_hsv.cpp test_body.cpp
  LIBS hamon::opencv)
# The face networks are fetched by scripts/setup.d/face-models.sh; tests that
# need them skip with a message when the folder is absent.
target_compile_definitions(test_identify PRIVATE
  HAMON_FACE_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/cache/face-api"
  HAMON_IDENTIFY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
