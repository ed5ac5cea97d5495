# SPDX-License-Identifier: MIT
# Installs curio to a temporary prefix, compiles every installed header alone, builds
# out-of-tree plug-ins of each kind against it with
# find_package(curio), and runs them through the installed curio-run by `path:`.
add_test(NAME cmake_export.out_of_tree_plugins
         COMMAND ${CMAKE_COMMAND}
           -DCURIO_BUILD_DIR=${CMAKE_BINARY_DIR}
           -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
           -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/first_baseline
           -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
           "-DPYTHON=$<$<BOOL:${CURIO_PYTHON}>:${Python3_EXECUTABLE}>"
           -DPYTHON_DIR=${CURIO_INSTALL_PYTHON_DIR}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/run_export_test.cmake)
set_tests_properties(cmake_export.out_of_tree_plugins PROPERTIES TIMEOUT 600)
