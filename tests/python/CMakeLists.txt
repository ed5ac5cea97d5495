# SPDX-License-Identifier: MIT
# The Python parts (docs/python.md): only where they are built (CURIO_PYTHON; never in the
# sanitized build, see the top-level CMakeLists.txt).
if(NOT CURIO_PYTHON)
  return()
endif()
curio_add_test(python_policy SOURCES python_policy_test.cpp)
target_compile_definitions(curio_python_policy_test PRIVATE CURIO_TEST_PYTHON="${Python3_EXECUTABLE}")
target_include_directories(curio_python_policy_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
