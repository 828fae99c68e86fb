# Finds hamon's dependencies. Eigen is required; every other one is optional
# and enables the component of the same name.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

find_package(nlohmann_json 3 QUIET)
# Debian's libopencv-dev and libopencv-contrib-dev (rgbd holds linemod).
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs ml dnn objdetect rgbd calib3d features2d video)
if(OpenCV_FOUND AND nlohmann_json_FOUND)
  set(HAMON_OPENCV_LIBS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
endif()

# Debian's PCL pulls in VTK, whose exported targets name MPI::MPI_C without
# finding MPI themselves: find it first (needs the C language).
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER)
  enable_language(C)
  find_package(MPI QUIET COMPONENTS C)
endif()
find_package(PCL QUIET COMPONENTS common io octree kdtree search sample_consensus segmentation surface filters features registration)
if(PCL_FOUND)
  set(HAMON_PCL_LIBS ${PCL_LIBRARIES})
  if(nlohmann_json_FOUND)
    list(APPEND HAMON_PCL_LIBS nlohmann_json::nlohmann_json)
  endif()
endif()

find_package(flann QUIET CONFIG)
if(TARGET flann::flann_cpp)
  set(HAMON_FLANN_LIBS flann::flann_cpp)
elseif(TARGET flann::flann)
  set(HAMON_FLANN_LIBS flann::flann)
endif()
find_package(nanoflann QUIET CONFIG)
if(HAMON_FLANN_LIBS AND TARGET nanoflann::nanoflann)
  list(APPEND HAMON_FLANN_LIBS nanoflann::nanoflann)
endif()

find_package(OpenNI2 QUIET MODULE)
if(OpenNI2_FOUND)
  set(HAMON_OPENNI2_LIBS OpenNI2::OpenNI2)
endif()

# hamon_add_component(name HAVE_DEFINE libs): an INTERFACE target hamon::<name>
# that adds the dependency to hamon::hamon, or nothing when it is missing.
# HAMON_COMPONENT_NAMES lists every component, found or not (the doc-example
# and header-check generators read it).
function(hamon_add_component name define libs)
  set(HAMON_COMPONENT_NAMES ${HAMON_COMPONENT_NAMES} ${name} PARENT_SCOPE)
  if(NOT libs)
    message(STATUS "hamon: component ${name} disabled (dependency not found)")
    return()
  endif()
  add_library(hamon_${name} INTERFACE)
  add_library(hamon::${name} ALIAS hamon_${name})
  set_target_properties(hamon_${name} PROPERTIES EXPORT_NAME ${name})
  target_link_libraries(hamon_${name} INTERFACE hamon ${libs})
  target_compile_definitions(hamon_${name} INTERFACE ${define}=1)
  if(name STREQUAL "pcl")
    target_include_directories(hamon_${name} INTERFACE ${PCL_INCLUDE_DIRS})
  endif()
  set(_hamon_export_targets ${_hamon_export_targets} hamon_${name} PARENT_SCOPE)
  set(HAMON_HAVE_${name} ON PARENT_SCOPE)
  message(STATUS "hamon: component ${name} enabled")
endfunction()
