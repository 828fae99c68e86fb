# A tiny outside project: builds against an installed hamon. The outer test
# (tests/package_test.cmake) installs hamon into a temporary prefix first.
cmake_minimum_required(VERSION 3.20)
project(hamon_package_test LANGUAGES CXX)
find_package(hamon CONFIG REQUIRED COMPONENTS opencv)
add_executable(uses_hamon main.cpp)
target_link_libraries(uses_hamon PRIVATE hamon::opencv)
