# SPDX-License-Identifier: MIT
# curio-ask (framework/apps/ask/: curio_ask.cpp and its parts, docs/ask.md): a person answers the agent's
# questions in a local web page. Built only when cpp-httplib is found; without it the tool
# is skipped, and so are its tests (they say why).
#
# Debian's libcpp-httplib-dev is built "split": httplib.h holds declarations only, the code
# is in libcpp-httplib.so, compiled with TLS, zlib and brotli on. Those switches change the
# library's classes, so a user must compile with the same defines: its pkg-config file has
# them. Without pkg-config data, httplib.h is taken as upstream's single header (all inline).
find_path(CURIO_HTTPLIB_INCLUDE_DIR httplib.h)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(CURIO_HTTPLIB_PC QUIET IMPORTED_TARGET cpp-httplib)
endif()
set(curio_httplib_target "")
if(CURIO_HTTPLIB_PC_FOUND)
  set(curio_httplib_target PkgConfig::CURIO_HTTPLIB_PC)
elseif(CURIO_HTTPLIB_INCLUDE_DIR)
  add_library(curio_httplib INTERFACE)
  target_include_directories(curio_httplib INTERFACE ${CURIO_HTTPLIB_INCLUDE_DIR})
  target_link_libraries(curio_httplib INTERFACE Threads::Threads)
  set(curio_httplib_target curio_httplib)
endif()

if(NOT curio_httplib_target)
  message(STATUS "curio: cpp-httplib not found (apt-get install libcpp-httplib-dev): "
                 "curio-ask is not built and its tests are skipped")
  return()
endif()
message(STATUS "curio: cpp-httplib found: building curio-ask")

# The page is one self-contained HTML file, compiled into the tool as a string so that an
# installed curio-ask needs no data files and the browser loads nothing from elsewhere.
set(curio_ask_page ${CMAKE_CURRENT_LIST_DIR}/index.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${curio_ask_page})
file(READ ${curio_ask_page} CURIO_ASK_PAGE)
string(FIND "${CURIO_ASK_PAGE}" ")curio_ask_page\"" curio_ask_clash)
if(NOT curio_ask_clash EQUAL -1)
  message(FATAL_ERROR "${curio_ask_page} contains the raw-string delimiter )curio_ask_page\"")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/ask_page.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/ask/ask_page.hpp @ONLY)

file(GLOB curio_ask_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
add_executable(curio-ask ${curio_ask_sources})
target_link_libraries(curio-ask PRIVATE curio_engine ${curio_httplib_target})
target_include_directories(curio-ask PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                             ${CMAKE_CURRENT_BINARY_DIR}/ask)
install(TARGETS curio-ask RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
