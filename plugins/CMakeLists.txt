# SPDX-License-Identifier: MIT
# Every folder plugins/<kind-dir>/<name>/ with a CMakeLists.txt is one plug-in.
foreach(kind_dir policies oracles vision)
  file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind_dir}/*)
  foreach(dir ${plugin_dirs})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
