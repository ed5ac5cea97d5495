# SPDX-License-Identifier: MIT
# Installs curio to a temporary prefix, builds an out-of-tree policy against it with
# find_package(curio), and runs it through the installed curio-run by `path:`.
add_test(NAME cmake_export.out_of_tree_policy
         COMMAND ${CMAKE_COMMAND}
           -DCURIO_BUILD_DIR=${CMAKE_BINARY_DIR}
           -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
           -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/first_baseline
           -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
           -P ${CMAKE_CURRENT_SOURCE_DIR}/run_export_test.cmake)
set_tests_properties(cmake_export.out_of_tree_policy PROPERTIES TIMEOUT 600)
