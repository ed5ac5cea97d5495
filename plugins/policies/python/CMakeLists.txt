# SPDX-License-Identifier: MIT
# The python policy (docs/python.md); only where CPython, NumPy and pybind11 were found.
if(NOT CURIO_PYTHON)
  return()
endif()
curio_add_plugin(NAME python KIND policy SOURCES python_policy.cpp LINK pybind11::embed curio_pybind curio::io)
