# The examples of docs/*.md, compiled and run by CTest so that the pages and
# the library cannot drift apart. An example is the C++ block between
#   <!-- example:begin [word ...] -->
#   ```cpp
#   ...
#   ```
#   <!-- example:end -->
# and becomes the test doc_example_<page> (doc_example_<page>_2 for the
# page's second one, and so on). It must exit non-zero on a wrong result. The
# words: a component it needs (one of HAMON_COMPONENT_NAMES: opencv, pcl,
# flann, openni2; the example is skipped without it, and is linked with it
# otherwise), `bz2` (it reads ROS bags: linked with libbz2), `quick` (it runs in
# seconds even at -O0; built with the tests in every build, while the others
# are built only when HAMON_BUILD_EXAMPLES is on).
list(JOIN HAMON_COMPONENT_NAMES "|" _components)
file(GLOB _pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
list(SORT _pages)
foreach(_page IN LISTS _pages)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_page})
  get_filename_component(_name ${_page} NAME_WE)
  string(MAKE_C_IDENTIFIER ${_name} _name)
  file(READ ${_page} _text)
  set(_n 0)
  while(TRUE)
    # markers count only at the start of a line (a page may quote them in prose)
    string(FIND "${_text}" "\n<!-- example:begin" _at)
    if(_at EQUAL -1)
      break()
    endif()
    math(EXPR _at "${_at} + 1")
    string(SUBSTRING "${_text}" ${_at} -1 _text)
    string(FIND "${_text}" "\n<!-- example:end -->" _end)
    if(_end EQUAL -1)
      message(FATAL_ERROR "docs/${_name}.md: <!-- example:begin --> without <!-- example:end -->")
    endif()
    math(EXPR _end "${_end} + 1")
    string(SUBSTRING "${_text}" 0 ${_end} _block)
    string(SUBSTRING "${_text}" ${_end} -1 _text)
    string(SUBSTRING "${_text}" 20 -1 _text)  # past the end marker
    if(NOT _block MATCHES "^<!-- example:begin([^>]*)-->\n```cpp\n(.*)```\n$")
      message(FATAL_ERROR "docs/${_name}.md: an example must be one ```cpp block between its markers")
    endif()
    set(_code "${CMAKE_MATCH_2}")
    string(REGEX REPLACE "[ \t]+" ";" _words "${CMAKE_MATCH_1}")
    list(FILTER _words EXCLUDE REGEX "^$")
    math(EXPR _n "${_n} + 1")
    set(_target doc_example_${_name})
    if(_n GREATER 1)
      set(_target doc_example_${_name}_${_n})
    endif()
    set(_libs "")
    set(_labels "")
    set(_ok 1)
    foreach(_w IN LISTS _words)
      if(_w STREQUAL "quick")
        list(APPEND _labels quick)
      elseif(_w MATCHES "^(${_components})$")
        if(TARGET hamon_${_w})
          list(APPEND _libs hamon_${_w})
        else()
          set(_ok 0)
        endif()
      elseif(_w STREQUAL "bz2")
        # libbz2, which io/rosbag.hpp needs (not a component: one function of one header)
        find_package(BZip2 QUIET)
        if(BZip2_FOUND)
          list(APPEND _libs BZip2::BZip2)
        else()
          set(_ok 0)
        endif()
      else()
        message(FATAL_ERROR "docs/${_name}.md: unknown word '${_w}' in <!-- example:begin -->")
      endif()
    endforeach()
    if(NOT _ok)
      message(STATUS "hamon: ${_target} skipped (component missing)")
      continue()
    endif()
    if(NOT HAMON_BUILD_EXAMPLES AND NOT _labels)
      # The longer examples are built with the example apps (4 min of CPU
      # for all of them in Release); the library code they call is tested by
      # the suites in every build. Builds without the apps (scripts/test's
      # sanitizer and g++ passes) build the quick ones only.
      continue()
    endif()
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/${_target}.cpp)
    hamon_write_if_changed(${_src} "${_code}")
    hamon_add_app(${_target} SOURCES ${_src} LIBS ${_libs})
    add_test(NAME ${_target} COMMAND ${_target})
    # each example runs in its own folder: files it writes stay in the build tree
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${_target}.run)
    set_tests_properties(${_target} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${_target}.run
      TIMEOUT 300 ENVIRONMENT "HAMON_DATA_DIR=${HAMON_DATA_DIR}")
    if(_labels)
      set_tests_properties(${_target} PROPERTIES LABELS "${_labels}")
    endif()
  endwhile()
endforeach()
