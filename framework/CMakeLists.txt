# SPDX-License-Identifier: MIT
# curio::sdk    - header-only plug-in SDK (what every out-of-tree plug-in links)
# curio::nn     - static PIC neural-network library, installed for plug-ins that use it
# curio_core    - parsing, program execution and question composition (static, PIC: the
#                 in-tree plug-ins link it too)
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

# curio::nn - the small neural-network library (layers, Adam, serialisation) that plug-ins
# may use; installed and exported with its headers <curio/nn/...>.
file(GLOB curio_nn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/nn/*.cpp)
add_library(curio_nn STATIC ${curio_nn_sources})
add_library(curio::nn ALIAS curio_nn)
set_target_properties(curio_nn PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME nn)
target_link_libraries(curio_nn PUBLIC curio_sdk)

file(GLOB_RECURSE curio_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
list(FILTER curio_core_sources EXCLUDE REGEX "/src/core/nn/")
add_library(curio_core STATIC ${curio_core_sources})
set_target_properties(curio_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(curio_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(curio_core PUBLIC curio_sdk curio_nn nlohmann_json::nlohmann_json yaml-cpp ${OpenCV_LIBS})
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
target_link_libraries(curio_engine PUBLIC curio_core spdlog::spdlog CLI11::CLI11
                                          Threads::Threads ${CMAKE_DL_LIBS})

file(GLOB curio_apps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
# curio-ask needs cpp-httplib and its embedded page: apps/ask_web/ask.cmake builds it.
list(FILTER curio_apps EXCLUDE REGEX "/curio_ask\\.cpp$")
foreach(app_source ${curio_apps})
  get_filename_component(app_stem ${app_source} NAME_WE)
  string(REPLACE "_" "-" app_name ${app_stem})
  add_executable(${app_name} ${app_source})
  target_link_libraries(${app_name} PRIVATE curio_engine)
  target_include_directories(${app_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  install(TARGETS ${app_name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
# curio-bench reports the flags it was built with beside its figures.
string(TOUPPER "${CMAKE_BUILD_TYPE}" curio_build_type)
set(curio_bench_flags "${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${curio_build_type}}")
if(CURIO_NATIVE)
  string(APPEND curio_bench_flags " -march=native")
endif()
string(STRIP "${curio_bench_flags}" curio_bench_flags)
target_compile_definitions(curio-bench PRIVATE CURIO_BENCH_CXX_FLAGS="${curio_bench_flags}")
# Its over-smoothing diagnostic (S) reads the learned policy's network internals.
target_include_directories(curio-bench PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policies/learned)
include(${CMAKE_CURRENT_SOURCE_DIR}/apps/ask_web/ask.cmake)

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
