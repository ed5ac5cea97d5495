# SPDX-License-Identifier: MIT
# The libraries, from the bottom up (docs/architecture.md):
# curio::sdk    - header-only plug-in SDK (what every out-of-tree plug-in links)
# curio::io, curio::nn, curio::vision, curio::clevr - exported libraries plug-ins may link
# curio_render, curio_learned, curio_core - internal libraries (headers in internal/curio/)
# curio_engine  - host side: plug-in loader, experiment files, rollout, results
# apps/*.cpp    - one tool each; apps/curio_run.cpp becomes bin/curio-run

add_library(curio_sdk INTERFACE)
add_library(curio::sdk ALIAS curio_sdk)
set_target_properties(curio_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(curio_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(curio_sdk INTERFACE Eigen3::Eigen)
target_compile_features(curio_sdk INTERFACE cxx_std_17)

# curio_add_library(<name> <source folder> [PUBLIC ...] [PRIVATE ...]): one static,
# position-independent library (plug-ins and the Python module are shared objects that
# link it) from every .cpp under src/<folder>/.
function(curio_add_library name folder)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  add_library(curio_${name} STATIC ${sources})
  set_target_properties(curio_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  target_include_directories(curio_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(curio_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

# The exported libraries: installed with their headers (<curio/io|nn|vision|clevr/...>)
# and found by out-of-tree plug-ins through find_package(curio).
#   curio::io     - bounded reads of regular files (checkpoints, images, data files)
#   curio::nn     - the small neural-network library (layers, Adam, serialisation)
#   curio::vision - the feature visual systems: frozen features + one MLP per concept
#   curio::clevr  - the program executor with CLEVR's semantics (the Oracle's engine)
curio_add_library(io io PUBLIC curio_sdk)
curio_add_library(nn nn PUBLIC curio_sdk PRIVATE curio_io)
curio_add_library(vision vision PUBLIC curio_sdk curio_nn
                                PRIVATE curio_io nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# The feature extractor spreads images over threads with curio's one pool, the header-only
# <curio/util/parallel.hpp> (internal, so not part of what vision exports).
target_include_directories(curio_vision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
curio_add_library(clevr clevr PUBLIC curio_sdk)
foreach(lib io nn vision clevr)
  add_library(curio::${lib} ALIAS curio_${lib})
endforeach()

# Internal libraries (not installed): their headers live under internal/curio/.
add_library(curio_internal_headers INTERFACE)
target_include_directories(curio_internal_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
#   curio_render  - the CLEVR-style scene sampler and ray-casting renderer
#   curio_learned - the learned policy's networks, inputs, A2C loss and checkpoint format
#                   (header-only), shared by its plug-in, the tests, curio-bench and fuzzing
#   curio_core    - readers of scenes, schemas, questions and YAML; the question composer
curio_add_library(render render PUBLIC curio_sdk curio_internal_headers PRIVATE ${OpenCV_LIBS})
add_library(curio_learned INTERFACE)
target_link_libraries(curio_learned INTERFACE curio_sdk curio_nn curio_io curio_internal_headers)
#   curio_pybind  - the round state as NumPy arrays (header-only), shared by the python
#                   policy plug-in and the curio Python module
add_library(curio_pybind INTERFACE)
target_link_libraries(curio_pybind INTERFACE curio_sdk curio_internal_headers)
curio_add_library(core core PUBLIC curio_sdk curio_io curio_internal_headers
                                   nlohmann_json::nlohmann_json yaml-cpp
                            PRIVATE curio_vision)
target_compile_definitions(curio_core PUBLIC
  CURIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CURIO_INSTALL_DATA_DIR="${CMAKE_INSTALL_PREFIX}/${CURIO_INSTALL_DATA_DIR}")

file(GLOB_RECURSE curio_engine_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/engine/*.cpp)
add_library(curio_engine STATIC ${curio_engine_sources})
# Position-independent like curio_core, so that the curio Python module (a shared object,
# python/) can link it.
set_target_properties(curio_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(curio_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(curio_engine PRIVATE
  CURIO_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${CURIO_INSTALL_PLUGIN_DIR}")
target_link_libraries(curio_engine PUBLIC curio_core curio_render curio_vision curio_clevr curio_nn
                                          curio_io ${OpenCV_LIBS} spdlog::spdlog CLI11::CLI11
                                          Threads::Threads ${CMAKE_DL_LIBS})

file(GLOB curio_apps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
# curio-ask (apps/ask/: several files, cpp-httplib and its embedded page) is built by
# apps/ask/ask.cmake.
foreach(app_source ${curio_apps})
  get_filename_component(app_stem ${app_source} NAME_WE)
  string(REPLACE "_" "-" app_name ${app_stem})
  add_executable(${app_name} ${app_source})
  target_link_libraries(${app_name} PRIVATE curio_engine)
  target_include_directories(${app_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  install(TARGETS ${app_name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
# curio-bench is a folder (apps/bench/: its command line and one file per kind of workload).
file(GLOB curio_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/bench/*.cpp)
add_executable(curio-bench ${curio_bench_sources})
target_link_libraries(curio-bench PRIVATE curio_engine)
target_include_directories(curio-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
install(TARGETS curio-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# It reports the flags it was built with beside its figures.
string(TOUPPER "${CMAKE_BUILD_TYPE}" curio_build_type)
set(curio_bench_flags "${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${curio_build_type}}")
if(CURIO_NATIVE)
  string(APPEND curio_bench_flags " -march=native")
endif()
string(STRIP "${curio_bench_flags}" curio_bench_flags)
target_compile_definitions(curio-bench PRIVATE CURIO_BENCH_CXX_FLAGS="${curio_bench_flags}")
# Its over-smoothing diagnostic (S) reads the learned policy's network internals.
target_link_libraries(curio-bench PRIVATE curio_learned)
include(${CMAKE_CURRENT_SOURCE_DIR}/apps/ask/ask.cmake)

# MPI (optional, on when found): curio-run spreads its units over the ranks of mpirun, and
# curio-train the episodes of each training batch.
option(CURIO_WITH_MPI "Build curio-run and curio-train with MPI support when MPI is found" ON)
if(CURIO_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    foreach(tool curio-run curio-train)
      target_sources(${tool} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/mpi/mpi_group.cpp)
      target_link_libraries(${tool} PRIVATE MPI::MPI_CXX)
      target_compile_definitions(${tool} PRIVATE CURIO_WITH_MPI=1)
    endforeach()
    message(STATUS "curio: MPI found (${MPI_CXX_LIBRARIES}): curio-run and curio-train run under mpirun")
  else()
    message(STATUS "curio: no MPI found; curio-run and curio-train run as one process")
  endif()
endif()
