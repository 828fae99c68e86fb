# Compile-time errors of the body module: each bad body must fail to build
# with its readable static_assert message; the control must build. The
# targets are EXCLUDE_FROM_ALL, so the normal build is not broken; each test
# builds its own target (serialised by a resource lock). What fails to
# compile does not depend on sanitizers, so the sanitized pass skips them.
if(HAMON_SANITIZE)
  return()
endif()
function(hamon_compile_case name case regex)
  add_executable(${name} EXCLUDE_FROM_ALL bad_body.cpp)
  target_link_libraries(${name} PRIVATE hamon)
  target_compile_definitions(${name} PRIVATE HAMON_BAD_CASE=${case})
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${name})
  set_tests_properties(${name} PROPERTIES RESOURCE_LOCK hamon_compile_fail TIMEOUT 300)
  if(regex)
    # passes only when the build fails with the expected message
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
  endif()
endfunction()

hamon_compile_case(compile_ok_body 0 "")
hamon_compile_case(compile_fail_body_parents 1 "parents must be topological")
hamon_compile_case(compile_fail_body_no_traits 2 "body_traits<B> is missing or incomplete")
hamon_compile_case(compile_fail_body_leg_parts 3 "joint_parts and leg_parts must name parts")
