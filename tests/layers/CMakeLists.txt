# SPDX-License-Identifier: MIT
# The house rules of the source tree (issue 20, docs/architecture.md "Layers"): the include
# graph keeps its layers, no function in framework/ grows past 80 lines, and every C++ file
# follows .clang-format.
find_program(CURIO_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME layers.include_graph
         COMMAND ${CURIO_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.py)
set_tests_properties(layers.include_graph PROPERTIES TIMEOUT 300)
find_program(CURIO_CTAGS NAMES ctags)
if(CURIO_CTAGS)
  add_test(NAME layers.function_lengths
           COMMAND ${CURIO_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/analysis/function_lengths.py
                   --max 80 --top 5 framework plugins
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  message(WARNING "curio: no ctags (universal-ctags; scripts/setup.sh installs it): "
                  "the function-length test is not registered")
endif()
# clang-format 14 exactly (Debian 12's): another version lays some lines out differently.
find_program(CURIO_CLANG_FORMAT NAMES clang-format-14)
if(CURIO_CLANG_FORMAT)
  add_test(NAME layers.format COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  message(WARNING "curio: no clang-format-14 (scripts/setup.sh installs it): the format test "
                  "is not registered")
endif()
