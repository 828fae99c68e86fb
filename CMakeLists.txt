cmake_minimum_required(VERSION 3.20)
project(hamon VERSION 0.1.0 DESCRIPTION "Header-only human activity monitoring from depth cameras and laser scanners" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.21)
  set(_hamon_top ${PROJECT_IS_TOP_LEVEL})
else()
  string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" _hamon_top)
endif()

option(HAMON_BUILD_TESTS "Build hamon's tests" ${_hamon_top})
option(HAMON_BUILD_EXAMPLES "Build hamon's example apps" ${_hamon_top})
option(HAMON_BUILD_BENCH "Build hamon's benchmarks and evaluation programs" ${_hamon_top})
option(HAMON_SANITIZE "Build tests and apps with AddressSanitizer and UBSan" OFF)
option(HAMON_UNITY_TESTS "Compile each module's tests as one translation unit (faster builds)" ON)
set(HAMON_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the public data sets (see ../shared/data/README.md)")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(hamonDependencies)

# ---- the core INTERFACE target: C++20 and Eigen only ----
add_library(hamon INTERFACE)
add_library(hamon::hamon ALIAS hamon)
target_include_directories(hamon INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(hamon INTERFACE cxx_std_20)
target_link_libraries(hamon INTERFACE Eigen3::Eigen)
set(_hamon_export_targets hamon)

# ---- components: each adds one dependency ----
hamon_add_component(opencv  HAMON_HAVE_OPENCV  "${HAMON_OPENCV_LIBS}")
hamon_add_component(pcl     HAMON_HAVE_PCL     "${HAMON_PCL_LIBS}")
hamon_add_component(flann   HAMON_HAVE_FLANN   "${HAMON_FLANN_LIBS}")
hamon_add_component(openni2 HAMON_HAVE_OPENNI2 "${HAMON_OPENNI2_LIBS}")

# ---- install and export ----
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${_hamon_export_targets} EXPORT hamonTargets)
install(EXPORT hamonTargets NAMESPACE hamon:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hamon)
configure_package_config_file(cmake/hamonConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hamonConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hamon)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hamonConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/hamonConfig.cmake ${PROJECT_BINARY_DIR}/hamonConfigVersion.cmake
  cmake/FindOpenNI2.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hamon)

# ---- project-internal builds ----
if(HAMON_BUILD_TESTS OR HAMON_BUILD_EXAMPLES OR HAMON_BUILD_BENCH)
  include(hamonInternal)
endif()
if(HAMON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HAMON_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HAMON_BUILD_BENCH)
  add_subdirectory(bench)
endif()
