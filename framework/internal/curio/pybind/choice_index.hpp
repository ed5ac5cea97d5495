// SPDX-License-Identifier: MIT
// curio/pybind/choice_index.hpp: one index of a question choice (target, concept,
// reference) taken from a Python value, strictly. pybind11's cast accepts loose types and
// fails on a large int with "Unable to cast Python instance to C++ type", naming nothing.
#pragma once

#include <climits>
#include <cstring>
#include <string>

#include <pybind11/pybind11.h>

namespace curio::python {

/// The value of `h` as an int index. An int or a NumPy integer passes; a bool (Python's or
/// NumPy's), a float, a str, bytes or anything without __index__ is a TypeError, an int
/// outside the C int range a ValueError, each naming `where` and `field` and the value.
inline int choice_index(pybind11::handle h, const std::string& where, const char* field) {
  namespace py = pybind11;
  const char* type = Py_TYPE(h.ptr())->tp_name;
  const bool numpy_bool =
      std::strcmp(type, "numpy.bool_") == 0 || std::strcmp(type, "numpy.bool") == 0;
  if (PyBool_Check(h.ptr()) || numpy_bool || PyFloat_Check(h.ptr()) || PyUnicode_Check(h.ptr()) ||
      PyBytes_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw py::type_error(where + ": " + field + " must be an int, got " +
                         py::repr(h).cast<std::string>() + " (" + type + ")");
  PyObject* index = PyNumber_Index(h.ptr());
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0 || v < INT_MIN || v > INT_MAX)
    throw py::value_error(where + ": " + field + " " + py::repr(h).cast<std::string>() +
                          " is out of range");
  return static_cast<int>(v);
}

}  // namespace curio::python
