# SPDX-License-Identifier: MIT
# The curio Python package (docs/python.md): <build>/python/curio/, with the _curio
# extension beside its .py files, so that PYTHONPATH=<build>/python imports it.
if(NOT CURIO_PYTHON)
  return()
endif()
# NO_EXTRAS: no link-time optimisation, which would double the link time for nothing here.
pybind11_add_module(curio_python MODULE NO_EXTRAS src/curio_module.cpp)
target_link_libraries(curio_python PRIVATE curio_engine)
target_link_libraries(curio_python PRIVATE curio_pybind)
set_target_properties(curio_python PROPERTIES
  OUTPUT_NAME _curio
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/curio)
# Copied at configure time; CMake reconfigures when one of them changes.
file(GLOB curio_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/curio/*.py)
foreach(source ${curio_python_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${CMAKE_BINARY_DIR}/python/curio/${name} COPYONLY)
endforeach()

# Installed where that python3 looks under the prefix (Debian's python3 reads
# <prefix>/lib/python3.X/dist-packages for /usr/local and /usr); for another prefix,
# PYTHONPATH=<prefix>/<CURIO_INSTALL_PYTHON_DIR> (docs/python.md). The installed module finds
# the installed plug-ins from where it lies.
set(CURIO_INSTALL_PYTHON_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "where cmake --install puts the curio Python package, under the prefix")
install(TARGETS curio_python LIBRARY DESTINATION ${CURIO_INSTALL_PYTHON_DIR}/curio)
install(FILES ${curio_python_sources} DESTINATION ${CURIO_INSTALL_PYTHON_DIR}/curio)
