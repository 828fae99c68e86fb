# Every public header compiles on its own, first in its translation unit, and
# a second include of it is harmless: a user may include any one header, in
# any order. The check is the build itself (an OBJECT library, one generated
# unit per header); nothing runs. A header needs the components that it or a
# hamon header it includes outside a `#if defined(HAMON_HAVE_...)` block
# includes the dependency of; it is checked only when those are available, and
# then with every available component linked, as a user who links them has.
# Skipped under the sanitizers, which add nothing to a compile-only check.
# Not part of `all` and not run by scripts/test: parsing all 152 headers once
# takes 12 min of CPU with clang (6.5 min on two cores, measured), a seventh of
# CI's hour, while the tests and apps compile every header already. Run it
# with `cmake --build build --target hamon_header_check` after changing
# includes (docs/getting-started.md).
if(HAMON_SANITIZE)
  return()
endif()

set(_inc ${PROJECT_SOURCE_DIR}/include)
file(GLOB_RECURSE _headers RELATIVE ${_inc} CONFIGURE_DEPENDS ${_inc}/hamon/*.hpp)
list(SORT _headers)

# A header's direct needs: third-party includes that name a component, and the
# hamon headers it includes unconditionally.
set(_dep_opencv "opencv2/")
set(_dep_pcl "pcl/")
set(_dep_flann "flann/|nanoflann")
set(_dep_openni2 "OpenNI.h")
foreach(c IN LISTS HAMON_COMPONENT_NAMES)
  if(NOT DEFINED _dep_${c})
    message(FATAL_ERROR "tests/headers: component '${c}' has no include pattern (_dep_${c})")
  endif()
endforeach()
foreach(h IN LISTS _headers)
  file(STRINGS ${_inc}/${h} _lines REGEX "^#(include|if|endif|else|elif)")
  set(_guarded 0)
  set(_needs "")
  set(_uses "")
  foreach(l IN LISTS _lines)
    if(l MATCHES "^#if.*HAMON_HAVE_")
      set(_guarded 1)
    elseif(l MATCHES "^#endif" AND _guarded)
      set(_guarded 0)
    elseif(NOT _guarded AND l MATCHES "^#include [<\"]([^>\"]+)[>\"]")
      set(_what ${CMAKE_MATCH_1})
      if(_what MATCHES "^hamon/")
        list(APPEND _uses ${_what})
      else()
        foreach(c IN LISTS HAMON_COMPONENT_NAMES)
          if(_what MATCHES "^(${_dep_${c}})")
            list(APPEND _needs ${c})
          endif()
        endforeach()
      endif()
    endif()
  endforeach()
  set(_needs_${h} ${_needs})
  set(_uses_${h} ${_uses})
endforeach()

# Transitive needs, to a fixed point (the include graph is shallow).
set(_changed 1)
while(_changed)
  set(_changed 0)
  foreach(h IN LISTS _headers)
    set(_all ${_needs_${h}})
    foreach(u IN LISTS _uses_${h})
      list(APPEND _all ${_needs_${u}})
    endforeach()
    list(REMOVE_DUPLICATES _all)
    list(SORT _all)
    if(NOT "${_all}" STREQUAL "${_needs_${h}}")
      set(_needs_${h} ${_all})
      set(_changed 1)
    endif()
  endforeach()
endwhile()

set(_sources "")
set(_skipped "")
foreach(h IN LISTS _headers)
  set(_ok 1)
  foreach(c IN LISTS _needs_${h})
    if(NOT TARGET hamon_${c})
      set(_ok 0)
    endif()
  endforeach()
  if(NOT _ok)
    list(APPEND _skipped ${h})
    continue()
  endif()
  string(MAKE_C_IDENTIFIER ${h} _id)
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/${_id}.cpp)
  hamon_write_if_changed(${_src} "#include <${h}>\n#include <${h}>\n")
  list(APPEND _sources ${_src})
endforeach()
if(_skipped)
  list(LENGTH _skipped _n)
  message(STATUS "hamon: header check skips ${_n} headers whose component is missing")
endif()

add_library(hamon_header_check OBJECT EXCLUDE_FROM_ALL ${_sources})
target_link_libraries(hamon_header_check PRIVATE hamon hamon_internal_flags)
foreach(c IN LISTS HAMON_COMPONENT_NAMES)
  if(TARGET hamon_${c})
    target_link_libraries(hamon_header_check PRIVATE hamon_${c})
  endif()
endforeach()
# Nothing is called, so only parsing matters: -O0 keeps the build cheap.
target_compile_options(hamon_header_check PRIVATE -O0)
set_target_properties(hamon_header_check PROPERTIES UNITY_BUILD OFF)
