# SPDX-License-Identifier: MIT
# Script for the cmake_export test (cmake -P): install, build out of tree, run.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}${err}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${CURIO_BUILD_DIR} --prefix ${prefix})
foreach(f bin/curio-run include/curio/plugin.hpp lib/cmake/curio/curioConfig.cmake
          lib/cmake/curio/curioPluginHelpers.cmake lib/curio/plugins/libcurio_oracle_clevr.so
          include/curio/nn/mlp.hpp lib/libcurio_nn.a share/curio/experiments/table1.yaml
          share/curio/experiments/checkpoints/learned.ckpt
          include/curio/vision/feature_visual_system.hpp lib/libcurio_vision.a
          include/curio/clevr/executor.hpp lib/libcurio_clevr.a
          include/curio/io/bounded_read.hpp lib/libcurio_io.a)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install is missing ${f}")
  endif()
endforeach()
# The Python package, imported from the install (not the build) by a python3 started
# elsewhere, runs an experiment with the installed plug-ins.
if(PYTHON)
  if(NOT EXISTS ${prefix}/${PYTHON_DIR}/curio/__init__.py)
    message(FATAL_ERROR "install is missing the curio Python package (${PYTHON_DIR}/curio)")
  endif()
  file(MAKE_DIRECTORY ${WORK_DIR}/python)
  file(WRITE ${WORK_DIR}/python/check.py "import os, sys
import curio
here = os.path.realpath(curio.__file__)
assert here.startswith(os.path.realpath(sys.argv[1])), here
exp = os.path.join(sys.argv[1], 'share/curio/experiments/quick.yaml')
r = curio.run(exp, ['output_dir=' + sys.argv[2], 'protocol.folds=1', 'protocol.images_per_fold=2',
                    'protocol.rounds=3', 'protocol.recall_at=[1, 3]',
                    'datasets.standard_test.generate.count=2',
                    'datasets.standard_test.generate.width=96',
                    'datasets.standard_test.generate.height=64',
                    'policies=[{label: Random, type: random}]'], progress=False)
assert r.failed == 0, r.failed
print('imported from', here)
")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR}
                          CURIO_CACHE_DIR=${WORK_DIR}/cache
                          ${PYTHON} ${WORK_DIR}/python/check.py ${prefix} ${WORK_DIR}/python/out
                  WORKING_DIRECTORY ${WORK_DIR}/python RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed curio Python package does not run:\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endif()

foreach(private engine core render learned)
  if(EXISTS ${prefix}/include/curio/${private})
    message(FATAL_ERROR "${private} headers must not be installed: their library is not exported")
  endif()
endforeach()

# Every installed header compiles on its own, against the installed package alone: one
# translation unit per header, linked into one plug-in so that the libraries resolve.
file(GLOB_RECURSE installed_headers RELATIVE ${prefix}/include ${prefix}/include/curio/*.hpp)
list(LENGTH installed_headers header_count)
if(header_count LESS 30)
  message(FATAL_ERROR "only ${header_count} headers installed:\n${installed_headers}")
endif()
set(headers_dir ${WORK_DIR}/headers)
set(header_sources)
foreach(header ${installed_headers})
  string(MAKE_C_IDENTIFIER ${header} stem)
  file(WRITE ${headers_dir}/${stem}.cpp "#include <${header}>\n#include <${header}>\n")
  list(APPEND header_sources ${stem}.cpp)
endforeach()
file(WRITE ${headers_dir}/CMakeLists.txt "cmake_minimum_required(VERSION 3.20)
project(curio_headers LANGUAGES CXX)
find_package(curio 3 REQUIRED)
add_library(each_header OBJECT ${header_sources})
target_link_libraries(each_header PRIVATE curio::sdk curio::io curio::nn curio::vision curio::clevr)
target_compile_options(each_header PRIVATE -Wall -Wextra -Werror)
")
run(${CMAKE_COMMAND} -S ${headers_dir} -B ${headers_dir}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${headers_dir}/build)
message(STATUS "each of the ${header_count} installed headers compiles on its own")

run(${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
foreach(so policy_first_unknown policy_mlp_scored vision_box_colour oracle_replaying)
  if(NOT EXISTS ${WORK_DIR}/build/libcurio_${so}.so)
    message(FATAL_ERROR "the out-of-tree plug-in was not built: libcurio_${so}.so")
  endif()
endforeach()

file(WRITE ${WORK_DIR}/tiny.yaml "schema_version: 1
experiment: export
seed: 3
output_dir: ${WORK_DIR}/results
datasets:
  tiny: {generate: {split: standard, subset: test, count: 4, width: 96, height: 64}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 2, rounds: 8, recall_at: [4, 8]}
vision: {path: build/libcurio_vision_box_colour.so}
oracle: {path: build/libcurio_oracle_replaying.so}
policies:
  - {label: First unknown, path: build/libcurio_policy_first_unknown.so}
  - {label: MLP scored, path: build/libcurio_policy_mlp_scored.so}
")
set(ENV{CURIO_CACHE_DIR} ${WORK_DIR}/cache)
run(${prefix}/bin/curio-run ${WORK_DIR}/tiny.yaml --quiet)
# The same experiment with the shipped Oracle: the out-of-tree one runs the same executor
# through curio::clevr, so every fold file must be identical.
file(READ ${WORK_DIR}/tiny.yaml tiny_text)
string(REPLACE "oracle: {path: build/libcurio_oracle_replaying.so}" "oracle: {type: clevr}"
       shipped_text "${tiny_text}")
string(REPLACE "${WORK_DIR}/results" "${WORK_DIR}/results_shipped" shipped_text "${shipped_text}")
file(WRITE ${WORK_DIR}/tiny_shipped.yaml "${shipped_text}")
run(${prefix}/bin/curio-run ${WORK_DIR}/tiny_shipped.yaml --quiet)
foreach(fold first_unknown/tiny/fold_00.csv first_unknown/tiny/fold_01.csv
             mlp_scored/tiny/fold_00.csv first_unknown/tiny/fold_00_recognition.csv)
  file(READ ${WORK_DIR}/results/export/${fold} ours)
  file(READ ${WORK_DIR}/results_shipped/export/${fold} shipped)
  if(NOT ours STREQUAL shipped)
    message(FATAL_ERROR "the out-of-tree Oracle's ${fold} differs from the shipped Oracle's")
  endif()
endforeach()
run(${prefix}/bin/curio-run --list-plugins)
if(NOT last_output MATCHES "policy +random")
  message(FATAL_ERROR "installed curio-run does not list its plug-ins:\n${last_output}")
endif()
file(READ ${WORK_DIR}/results/export/manifest.json manifest)
if(NOT manifest MATCHES "\"name\": \"first_unknown\"")
  message(FATAL_ERROR "manifest does not name the out-of-tree policy:\n${manifest}")
endif()
foreach(name mlp_scored box_colour replaying)
  if(NOT manifest MATCHES "\"name\": \"${name}\"")
    message(FATAL_ERROR "manifest does not name the out-of-tree plug-in ${name}:\n${manifest}")
  endif()
endforeach()
file(READ ${WORK_DIR}/results/export/mlp_scored/tiny/fold_00.csv nn_csv)
if(NOT nn_csv MATCHES ",answer,")
  message(FATAL_ERROR "the out-of-tree nn policy got no valid answer:\n${nn_csv}")
endif()
# A plug-in that uses a symbol it does not link fails when it is built, not when loaded.
file(MAKE_DIRECTORY ${WORK_DIR}/unlinked)
file(WRITE ${WORK_DIR}/unlinked/CMakeLists.txt "cmake_minimum_required(VERSION 3.20)
project(unlinked LANGUAGES CXX)
find_package(curio 3 REQUIRED)
curio_add_plugin(NAME unlinked KIND policy SOURCES ${PROJECT_DIR}/mlp_scored_policy.cpp)
")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/unlinked -B ${WORK_DIR}/unlinked/build
                        -DCMAKE_PREFIX_PATH=${prefix} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/unlinked/build
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a plug-in using curio::nn without linking it built; --no-undefined is missing")
endif()
if(NOT "${out}${err}" MATCHES "undefined reference")
  message(FATAL_ERROR "the unlinked plug-in failed for another reason:\n${out}\n${err}")
endif()
file(READ ${WORK_DIR}/results/export/first_unknown/tiny/fold_00.csv csv)
if(NOT csv MATCHES ",answer,")
  message(FATAL_ERROR "the out-of-tree policy got no valid answer:\n${csv}")
endif()
message(STATUS "out-of-tree policy ran through the installed curio-run")

# docs/tutorial.md, step by step: the example builds against the installed SDK, and its
# experiment file runs as the tutorial says, from the example's own folder. So the
# tutorial cannot rot without this test failing.
file(COPY ${EXAMPLE_DIR}/ DESTINATION ${WORK_DIR}/tutorial)
run(${CMAKE_COMMAND} -S ${WORK_DIR}/tutorial -B ${WORK_DIR}/tutorial/build
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/tutorial/build)
execute_process(COMMAND ${prefix}/bin/curio-run first_baseline.yaml --quiet
                        --set datasets.small.generate.count=12 --set protocol.images_per_fold=4
                WORKING_DIRECTORY ${WORK_DIR}/tutorial RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the tutorial's experiment failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${WORK_DIR}/tutorial/results/first_baseline/table.md table)
foreach(row "| Most uncertain |" "| Most uncertain (repeats refused) |" "| Random |")
  string(FIND "${table}" "${row}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the tutorial's table has no row '${row}':\n${table}")
  endif()
endforeach()
message(STATUS "the tutorial's baseline built and ran against the installed SDK")
