# Installs hamon into a temporary prefix and builds tests/package against it.
if(NOT TARGET hamon::opencv OR HAMON_SANITIZE)
  return()
endif()
add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
set_tests_properties(package_find_package PROPERTIES TIMEOUT 600)
