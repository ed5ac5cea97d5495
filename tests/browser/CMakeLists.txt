# SPDX-License-Identifier: MIT
# The browser test of curio-ask's page (ask_test.mjs). Registered only when everything it
# needs is here: curio-ask itself (cpp-httplib), node, Chromium, and puppeteer-core installed
# by `npm ci` in this folder (scripts/browser-tests.sh does all of it and re-runs CMake).
find_program(CURIO_NODE node)
find_program(CURIO_CHROMIUM NAMES chromium chromium-browser)
set(curio_browser_missing "")
if(NOT TARGET curio-ask)
  list(APPEND curio_browser_missing "curio-ask (cpp-httplib)")
endif()
if(NOT CURIO_NODE)
  list(APPEND curio_browser_missing "node")
endif()
if(NOT CURIO_CHROMIUM)
  list(APPEND curio_browser_missing "chromium")
endif()
if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/puppeteer-core/package.json)
  list(APPEND curio_browser_missing "puppeteer-core (npm ci in tests/browser)")
endif()
if(curio_browser_missing)
  string(REPLACE ";" ", " curio_browser_missing "${curio_browser_missing}")
  message(STATUS "curio: browser test not registered, missing: ${curio_browser_missing} "
                 "(scripts/browser-tests.sh installs them)")
  return()
endif()
add_test(NAME CurioAskBrowser COMMAND ${CURIO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/ask_test.mjs)
set_tests_properties(CurioAskBrowser PROPERTIES TIMEOUT 600
  ENVIRONMENT "CURIO_TEST_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};CURIO_TEST_DATA=${PROJECT_SOURCE_DIR}/data;CHROMIUM=${CURIO_CHROMIUM};CURIO_SHOTS_DIR=${CMAKE_CURRENT_BINARY_DIR}/screenshots")
add_test(NAME CurioReportBrowser COMMAND ${CURIO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/report_test.mjs)
set_tests_properties(CurioReportBrowser PROPERTIES TIMEOUT 600
  ENVIRONMENT "CURIO_TEST_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};CURIO_TEST_SOURCE=${PROJECT_SOURCE_DIR};CHROMIUM=${CURIO_CHROMIUM};CURIO_SHOTS_DIR=${CMAKE_CURRENT_BINARY_DIR}/screenshots")
