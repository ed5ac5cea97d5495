# SPDX-License-Identifier: MIT
# Registrations that must not compile; each test builds one and expects the static_assert.
foreach(case register_non_policy register_without_default_constructor)
  add_library(compile_fail_${case} OBJECT EXCLUDE_FROM_ALL ${case}.cpp)
  target_link_libraries(compile_fail_${case} PRIVATE curio::sdk)
  add_test(NAME compile_fail.${case}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target compile_fail_${case})
endforeach()
set_tests_properties(compile_fail.register_non_policy PROPERTIES
  PASS_REGULAR_EXPRESSION "NotAPolicy must derive publicly from ::curio::Policy")
set_tests_properties(compile_fail.register_without_default_constructor PROPERTIES
  PASS_REGULAR_EXPRESSION "NeedsArgument needs a public default constructor")
