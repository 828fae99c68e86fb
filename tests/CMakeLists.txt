find_package(doctest REQUIRED)
add_library(hamon_test_main STATIC test_main.cpp)
target_link_libraries(hamon_test_main PUBLIC doctest::doctest hamon hamon_internal_flags)
# The tests make HAMON_ASSERT throw hamon::AssertionError so that broken
# preconditions can be checked.
target_compile_definitions(hamon_test_main PUBLIC HAMON_ASSERT_THROWS=1)
# Under clang, doctest's CHECK_THROWS_AS does not cast its expression to void,
# so every check that a [[nodiscard]] function throws would warn. Linked after
# hamon_internal_flags (hamon_add_test) so that it follows -Wall.
add_library(hamon_test_warnings INTERFACE)
target_compile_options(hamon_test_warnings INTERFACE $<$<CXX_COMPILER_ID:Clang>:-Wno-unused-result>)
target_include_directories(hamon_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# tests/package is an outside project, built by tests/zz_package.
hamon_add_subdirectories(package)
