# SPDX-License-Identifier: MIT
# curio_add_plugin(NAME <name> KIND <policy|oracle|vision> SOURCES <files...> [LINK <targets...>])
# (LINK curio::nn for a plug-in that uses <curio/nn/...>, curio::vision for <curio/vision/...>,
# curio::clevr for <curio/clevr/...>, curio::io for <curio/io/...>.)
#
# Builds one curio plug-in as a MODULE library (dlopen-only) named
# libcurio_<kind>_<name>.so, linked against curio::sdk, with hidden visibility so the
# only exported symbol is the registration entry. In curio's own tree it lands in
# <build>/plugins and installs to <libdir>/curio/plugins.
function(curio_add_plugin)
  cmake_parse_arguments(ARG "" "NAME;KIND" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_KIND OR NOT ARG_SOURCES)
    message(FATAL_ERROR "curio_add_plugin: NAME, KIND and SOURCES are required")
  endif()
  if(NOT ARG_KIND MATCHES "^(policy|oracle|vision)$")
    message(FATAL_ERROR "curio_add_plugin: KIND must be policy, oracle or vision, got '${ARG_KIND}'")
  endif()
  set(target curio_${ARG_KIND}_${ARG_NAME})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE curio::sdk ${ARG_LINK})
  # A symbol the plug-in uses but does not link fails here, at build time, not at dlopen.
  # (Sanitizer builds leave their runtime's symbols to the host executable.)
  if(NOT CURIO_SANITIZE AND NOT CURIO_BUILD_FUZZERS)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  set_target_properties(${target} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    POSITION_INDEPENDENT_CODE ON
    PREFIX "lib"
    OUTPUT_NAME ${target})
  if(DEFINED CURIO_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CURIO_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${target} LIBRARY DESTINATION ${CURIO_INSTALL_PLUGIN_DIR})
    # The shipped plug-ins, for the main job's target (curio_main).
    set_property(GLOBAL APPEND PROPERTY CURIO_SHIPPED_PLUGINS ${target})
  endif()
  set(CURIO_LAST_PLUGIN_TARGET ${target} PARENT_SCOPE)
endfunction()
