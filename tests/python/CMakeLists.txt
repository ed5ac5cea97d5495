# SPDX-License-Identifier: MIT
# The Python parts (docs/python.md): only where they are built (CURIO_PYTHON; never in the
# sanitized build, see the top-level CMakeLists.txt).
if(NOT CURIO_PYTHON)
  return()
endif()
curio_add_test(python_policy SOURCES python_policy_test.cpp)
target_compile_definitions(curio_python_policy_test PRIVATE CURIO_TEST_PYTHON="${Python3_EXECUTABLE}")
target_include_directories(curio_python_policy_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# curio as a Python module: Env against curio-run, curio.run() against curio-run's bytes.
add_test(NAME python.module COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/env_test.py -v)
set_tests_properties(python.module PROPERTIES TIMEOUT 300 ENVIRONMENT
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CURIO_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR};CURIO_TEST_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
