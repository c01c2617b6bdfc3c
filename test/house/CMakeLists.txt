# The house's rules, checked: the layering of docs/ARCHITECTURE.md.
fieldslam_add_test(house_layering_test SOURCES layering_test.cpp LABEL unit)
# Every C++ file as clang-format makes it.
add_test(NAME house.clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh
                                         ${PROJECT_SOURCE_DIR})
set_tests_properties(house.clang_format PROPERTIES LABELS unit TIMEOUT 120)

fieldslam_scale_test_timeouts()
