# Helpers for hamon's own tests, examples and benchmarks. Nothing here is
# exported: users get no global flags from hamon.
add_library(hamon_internal_flags INTERFACE)
target_compile_options(hamon_internal_flags INTERFACE -Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion -Wno-deprecated-anon-enum-enum-conversion)
target_compile_definitions(hamon_internal_flags INTERFACE HAMON_DATA_DIR="${HAMON_DATA_DIR}")
target_compile_definitions(hamon_internal_flags INTERFACE HAMON_MODEL_DIR="${PROJECT_SOURCE_DIR}/models")
if(HAMON_SANITIZE)
  target_compile_options(hamon_internal_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(hamon_internal_flags INTERFACE -fsanitize=address,undefined)
  # Under ASan Eigen stops trusting malloc's alignment and offsets its blocks,
  # which prebuilt libraries (PCL) then free() directly; glibc's malloc is
  # 16-byte aligned on x86-64, all Eigen needs.
  target_compile_definitions(hamon_internal_flags INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
find_package(Threads REQUIRED)
target_link_libraries(hamon_internal_flags INTERFACE Threads::Threads)

# hamon_add_test(<module> SOURCES ... [LIBS ...] [TIMEOUT s] [COST s]
# [LABELS ...]): one doctest executable per module, registered with CTest as
# test_<module>. COST (its seconds under the sanitizers) makes `ctest -j`
# start the longest suites first on a fresh build, which has no timings of its
# own yet. LABELS quick: the suite runs in seconds even at -O0, so
# scripts/test also runs it in the g++ -O0 build (`ctest -L quick`).
function(hamon_add_test module)
  cmake_parse_arguments(T "" "TIMEOUT;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(test_${module} ${T_SOURCES})
  target_link_libraries(test_${module} PRIVATE hamon_test_main hamon ${T_LIBS} hamon_internal_flags hamon_test_warnings)
  if(HAMON_UNITY_TESTS)
    # One translation unit per module: its files include the same heavy
    # headers (PCL, OpenCV, the forest and tracker templates) and instantiate
    # the same templates; compiled once, CI's two builds take far less time.
    set_target_properties(test_${module} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  add_test(NAME test_${module} COMMAND test_${module} --force-colors=0)
  set_tests_properties(test_${module} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "HAMON_DATA_DIR=${HAMON_DATA_DIR}")
  if(T_COST)
    set_tests_properties(test_${module} PROPERTIES COST ${T_COST})
  endif()
  if(T_LABELS)
    set_tests_properties(test_${module} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# Extra compile options of the example and benchmark programs (not of the
# tests or the doc examples, which run). CI sets -O0 through scripts/test's
# HAMON_APPS_FLAGS: it only checks that the 27 programs compile and link,
# which -O0 does in about half the time of -O3 (docs/getting-started.md).
set(HAMON_APPS_FLAGS "" CACHE STRING "Extra compile options of the example and benchmark programs (e.g. -O0 to only check that they build)")

# hamon_add_app(<name> SOURCES ... [LIBS ...] [DIR bench|examples]): an
# example or benchmark program, built to build/<dir>/<name>.
function(hamon_add_app name)
  cmake_parse_arguments(A "" "DIR" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE hamon ${A_LIBS} hamon_internal_flags)
  if(A_DIR)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${A_DIR})
    if(HAMON_APPS_FLAGS)
      separate_arguments(_flags UNIX_COMMAND "${HAMON_APPS_FLAGS}")
      target_compile_options(${name} PRIVATE ${_flags})  # after the build type's flags: -O0 wins over -O3
    endif()
  endif()
endfunction()

# Writes `content` to `path` only when it differs from what is there, so that
# files generated at configure time (doc examples, header checks) are not
# recompiled by every reconfigure.
function(hamon_write_if_changed path content)
  set(_old "")
  if(EXISTS ${path})
    file(READ ${path} _old)
  endif()
  if(NOT _old STREQUAL content)
    file(WRITE ${path} "${content}")
  endif()
endfunction()

# Adds every direct subfolder of the current folder that has a CMakeLists.txt,
# so a module's tests, apps and benchmarks need no edit of a shared file.
# Names given as arguments are skipped.
macro(hamon_add_subdirectories)
  set(_hamon_skip ${ARGN})
  file(GLOB _hamon_children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _hamon_children)
  foreach(_child IN LISTS _hamon_children)
    if(NOT _child IN_LIST _hamon_skip AND IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_child}/CMakeLists.txt)
      # a ".d" binary folder, so that a program may be built to build/<dir>/<name>
      add_subdirectory(${_child} ${CMAKE_CURRENT_BINARY_DIR}/${_child}.d)
    endif()
  endforeach()
endmacro()
