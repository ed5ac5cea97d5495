# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# Paths the tests read: the repository (with its real CLEVR fixtures under data/, CC BY 4.0,
# data/LICENSE-CLEVR.md) and the build tree. Nothing outside the repository.
# mpirun, for the test that a run spread over processes writes a one-process run's bytes.
find_program(CURIO_MPIEXEC NAMES mpirun mpiexec)
if(NOT CURIO_MPIEXEC)
  set(CURIO_MPIEXEC "")
endif()
set(CURIO_TEST_DEFINITIONS
  CURIO_TEST_MPIEXEC="${CURIO_MPIEXEC}"
  CURIO_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CURIO_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  CURIO_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
  CURIO_TEST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  CURIO_TEST_PLUGIN_DIR="${CURIO_PLUGIN_OUTPUT_DIR}")

# curio_add_test(<name> SOURCES <files...> [LINK <targets...>]): target curio_<name>_test.
function(curio_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  set(target curio_${name}_test)
  add_executable(${target} ${ARG_SOURCES})
  # Apart from the tools in bin/, one level below the build root as bin/ is, so that a
  # test's own plug-in search (its folder/../plugins) finds the build's plug-ins as a tool's.
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${target} PRIVATE curio_engine curio_learned GTest::gtest GTest::gtest_main
                                          ${ARG_LINK})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/framework/src
                                               ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE ${CURIO_TEST_DEFINITIONS})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Every tests/unit/<unit>_test.cpp is its own test program; tests/e2e/*_test.cpp too.
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
if(CURIO_SANITIZE)
  # The allocation-count tests replace malloc; AddressSanitizer owns malloc, so under it
  # they would count nothing (or crash). The plain build runs them.
  list(FILTER unit_tests EXCLUDE REGEX "_alloc_test\\.cpp$")
endif()
foreach(test_source ${unit_tests})
  get_filename_component(stem ${test_source} NAME_WE)
  string(REGEX REPLACE "_test$" "" unit ${stem})
  curio_add_test(${unit} SOURCES ${test_source})
endforeach()

# Extra test wiring (plug-in fixtures, compile-fail and install tests) lives beside them.
foreach(sub plugins hostile compile_fail cmake_export browser analysis python layers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
