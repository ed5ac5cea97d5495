# SPDX-License-Identifier: MIT
# The analysis scripts (scripts/analysis/) on a real tiny run: each number they print must
# agree with the files it comes from.
find_program(CURIO_PYTHON3 NAMES python3)
if(CURIO_PYTHON3)
  add_test(NAME analysis.scripts
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_analysis_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                   ${PROJECT_SOURCE_DIR} ${CURIO_PYTHON3})
  set_tests_properties(analysis.scripts PROPERTIES TIMEOUT 300)
endif()
