find_package(nlohmann_json REQUIRED)
hamon_add_test(body SOURCES test_human10.cpp test_makehuman.cpp test_motion.cpp LIBS nlohmann_json::nlohmann_json)

# The example of docs/body.md, extracted at configure time so the page and
# the test cannot drift apart; CTest runs it (it exits non-zero on a wrong result).
set(_doc ${PROJECT_SOURCE_DIR}/docs/body.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_doc})
file(READ ${_doc} _doc_text)
string(REGEX MATCH "<!-- example:begin -->\n```cpp\n(.*)```\n<!-- example:end -->" _doc_match "${_doc_text}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "docs/body.md: no example between <!-- example:begin --> and <!-- example:end -->")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/doc_example_body.cpp "${CMAKE_MATCH_1}")
hamon_add_app(doc_example_body SOURCES ${CMAKE_CURRENT_BINARY_DIR}/doc_example_body.cpp)
add_test(NAME doc_example_body COMMAND doc_example_body)
set_tests_properties(doc_example_body PROPERTIES LABELS quick)
