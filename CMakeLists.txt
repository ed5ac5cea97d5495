# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.20)
project(curio VERSION 3.0.0 DESCRIPTION "Learning to ask questions to learn visual recognition"
        LANGUAGES CXX)

option(CURIO_BUILD_TESTS "Build the test suite" ON)
option(CURIO_BUILD_BENCHMARKS "Build the benchmarks (google/benchmark)" ON)
# On by default: a build from source runs where it was built, and -march=native lets Eigen use
# AVX2/AVX-512 and FMA, which halves a Table 1 fold (docs/performance.md). FMA rounds
# differently, so result files may differ in their last digits between CPUs (on this
# machine a fold's files came out byte-identical). -DCURIO_NATIVE=OFF builds portable
# x86-64 binaries (SSE2), e.g. for a package or a cluster of mixed CPUs.
option(CURIO_NATIVE "Compile everything for this machine's CPU (-march=native)" ON)
# Both instrument the whole build (framework and plug-ins too), so use their own build folder:
# scripts/test.sh --sanitize (build-asan/) and scripts/fuzz.sh (build-fuzz/).
option(CURIO_SANITIZE "Build everything with AddressSanitizer and UBSan (-O1 -g)" OFF)
option(CURIO_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
# CI sets it (scripts/test.sh with CI=true): a new warning in curio's own code fails the
# build. Third-party headers are included as system headers and give none (curio/eigen.hpp
# silences the one GCC 12 reports from its own AVX-512 header anyway).
option(CURIO_WERROR "Treat compiler warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Plug-ins land in <build>/plugins, where the tools look when run from the build tree.
set(CURIO_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)
set(CURIO_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/curio/plugins)
set(CURIO_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/curio)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CURIO_WERROR)
  add_compile_options(-Werror)
endif()
if(CURIO_NATIVE)
  add_compile_options(-march=native)
endif()
if(CURIO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CURIO_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CURIO_BUILD_FUZZERS needs clang (libFuzzer), not "
                        "${CMAKE_CXX_COMPILER_ID}: configure with CXX=clang++-14")
  endif()
  # The libraries the fuzzers link must carry coverage and sanitizer instrumentation too.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/curioPluginHelpers.cmake)

# Python (docs/python.md): the python policy plug-in embeds CPython, the curio module is a
# pybind11 extension; both need Debian's python3-dev, python3-numpy and pybind11-dev
# (scripts/setup.sh). Off in sanitized and fuzzing builds: libpython, NumPy and torch are
# not instrumented, keep allocations for the life of the process (LeakSanitizer would
# report the interpreter itself) and an ASan runtime would have to be preloaded into every
# Python process; the plain build runs the Python tests.
option(CURIO_PYTHON "Build the python policy plug-in and the curio Python module" ON)
if(CURIO_PYTHON AND (CURIO_SANITIZE OR CURIO_BUILD_FUZZERS))
  message(STATUS "curio: no Python parts in a sanitized or fuzzing build")
  set(CURIO_PYTHON OFF)
endif()
if(CURIO_PYTHON)
  # Debian's interpreter, whose packages (numpy, torch) the tests import, even where a
  # pyenv or venv python3 comes first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development NumPy)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
    message(WARNING "curio: building without Python policies and the curio module (missing: "
                    "python3-dev, python3-numpy or pybind11-dev; scripts/setup.sh installs them)")
    set(CURIO_PYTHON OFF)
  endif()
endif()

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(python)
# What the main job (scripts/run-main.sh: curio-run experiments/table1.yaml) needs, and no
# test: the tools that run and redraw an experiment and every shipped plug-in.
get_property(curio_shipped_plugins GLOBAL PROPERTY CURIO_SHIPPED_PLUGINS)
add_custom_target(curio_main)
add_dependencies(curio_main curio-run curio-report ${curio_shipped_plugins})
if(CURIO_NATIVE)
  # Eigen's alignment follows the instruction set (16 bytes for SSE2, 32 for AVX, 64 for
  # AVX-512), and a matrix allocated on one side of the plug-in boundary is freed on the
  # other: out-of-tree plug-ins must be compiled for the same instruction set.
  target_compile_options(curio_sdk INTERFACE -march=native)
endif()
if(CURIO_SANITIZE)
  # A sanitized install builds its out-of-tree plug-ins sanitized too (tests/cmake_export):
  # curio_nn's instrumented objects need the runtimes, and Eigen allocates differently under
  # ASan (it stops trusting malloc's alignment), so a matrix made on one side of the plug-in
  # boundary and freed on the other needs both sides built alike.
  target_compile_options(curio_sdk INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(curio_sdk INTERFACE -fsanitize=address,undefined)
endif()

if(CURIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CURIO_BUILD_BENCHMARKS AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# The fuzz targets: libFuzzer executables (CURIO_BUILD_FUZZERS), and replays of their corpora
# and past crashes as tests (CURIO_BUILD_TESTS).
if(CURIO_BUILD_FUZZERS OR CURIO_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

# ---- install and CMake package -------------------------------------------------------------
include(CMakePackageConfigHelpers)
# framework/include holds exactly the public headers: the SDK and the exported libraries'
# (the internal ones live in framework/internal and are never installed).
install(DIRECTORY framework/include/curio DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY experiments/schemas DESTINATION ${CURIO_INSTALL_DATA_DIR})
install(TARGETS curio_sdk curio_io curio_nn curio_vision curio_clevr EXPORT curioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The experiment files with their shipped checkpoints, so that an installed curio runs
# `curio-run <prefix>/share/curio/experiments/table1.yaml` as the source tree does.
install(DIRECTORY experiments/ DESTINATION ${CURIO_INSTALL_DATA_DIR}/experiments
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md" PATTERN "*.ckpt" PATTERN "*.ckpt.json"
        PATTERN "schemas" EXCLUDE)
install(EXPORT curioTargets NAMESPACE curio:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/curio)
export(EXPORT curioTargets NAMESPACE curio:: FILE ${CMAKE_BINARY_DIR}/curioTargets.cmake)
configure_package_config_file(cmake/curioConfig.cmake.in
  ${CMAKE_BINARY_DIR}/curioConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/curio)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/curioConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/curioConfig.cmake ${CMAKE_BINARY_DIR}/curioConfigVersion.cmake
              cmake/curioPluginHelpers.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/curio)
