# SPDX-License-Identifier: MIT
# Deliberately broken plug-ins, one per loader check, and the loader test that uses them.
# They go to <build>/test-plugins, out of the tools' search path.
set(fixture_dir ${CMAKE_BINARY_DIR}/test-plugins)
set(fixture_defs)
set(fixture_targets)
foreach(fixture good_policy bad_abi_version bad_info_size no_entry_symbol wrong_kind
                empty_name markup_name throws_in_configure throws_in_choose throws_in_constructor
                undefined_symbol)
  add_library(fixture_${fixture} MODULE EXCLUDE_FROM_ALL ${fixture}.cpp)
  target_link_libraries(fixture_${fixture} PRIVATE curio::sdk)
  set_target_properties(fixture_${fixture} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${fixture_dir} PREFIX "lib" OUTPUT_NAME curio_fixture_${fixture}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  string(TOUPPER ${fixture} upper)
  list(APPEND fixture_defs FIXTURE_${upper}="$<TARGET_FILE:fixture_${fixture}>")
  list(APPEND fixture_targets fixture_${fixture})
endforeach()

curio_add_test(plugin_loader SOURCES plugin_loader_test.cpp)
target_compile_definitions(curio_plugin_loader_test PRIVATE ${fixture_defs}
                           FIXTURE_DIR="${fixture_dir}")
add_dependencies(curio_plugin_loader_test ${fixture_targets})

# A stray file that ends the process from a static constructor: in a folder of its own, since
# a registry that scans it (a listing) ends with it.
add_library(fixture_stray_exits MODULE EXCLUDE_FROM_ALL stray_exits.cpp)
set_target_properties(fixture_stray_exits PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-plugins-stray PREFIX "lib"
  OUTPUT_NAME curio_stray_exits)

# A policy that sets the locale and moves the working directory (the host's guard of
# process-wide state, hostile_run_test.cpp), in a folder of its own so that the registry
# listings of plugin_loader_test.cpp do not see it.
# With it, a policy that ends the process (exit, abort, a segfault): the host's unit guard.
foreach(fixture changes_process_state ends_process bad_default)
  add_library(fixture_${fixture} MODULE EXCLUDE_FROM_ALL ${fixture}.cpp)
  target_link_libraries(fixture_${fixture} PRIVATE curio::sdk)
  set_target_properties(fixture_${fixture} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-plugins-state PREFIX "lib"
    OUTPUT_NAME curio_fixture_${fixture}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endforeach()
