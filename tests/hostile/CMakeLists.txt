# SPDX-License-Identifier: MIT
# The hostile-input suite: each test feeds a real tool one bad input, interruption or
# concurrent run, and checks for a located one-line error, a non-zero exit, and that
# nothing outside the tool's own output was written or removed.
file(GLOB hostile_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${hostile_tests})
  get_filename_component(stem ${test_source} NAME_WE)
  string(REGEX REPLACE "_test$" "" unit ${stem})
  curio_add_test(${unit} SOURCES ${test_source})
  target_compile_definitions(curio_${unit}_test PRIVATE
    FIXTURE_THROWS_IN_CHOOSE="$<TARGET_FILE:fixture_throws_in_choose>"
    FIXTURE_GOOD_POLICY="$<TARGET_FILE:fixture_good_policy>"
    FIXTURE_STRAY_EXITS="$<TARGET_FILE:fixture_stray_exits>"
    FIXTURE_CHANGES_PROCESS_STATE="$<TARGET_FILE:fixture_changes_process_state>"
    FIXTURE_ENDS_PROCESS="$<TARGET_FILE:fixture_ends_process>"
    FIXTURE_BAD_DEFAULT="$<TARGET_FILE:fixture_bad_default>")
  target_include_directories(curio_${unit}_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(curio_${unit}_test fixture_throws_in_choose fixture_good_policy fixture_stray_exits
                   fixture_changes_process_state fixture_ends_process
                   fixture_bad_default)
endforeach()
