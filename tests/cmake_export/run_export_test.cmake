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
          share/curio/experiments/checkpoints/learned.ckpt)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install is missing ${f}")
  endif()
endforeach()
foreach(private engine core)
  if(EXISTS ${prefix}/include/curio/${private})
    message(FATAL_ERROR "${private} headers must not be installed: their library is not exported")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
set(so ${WORK_DIR}/build/libcurio_policy_first_unknown.so)
if(NOT EXISTS ${so})
  message(FATAL_ERROR "the out-of-tree plug-in was not built at ${so}")
endif()

file(WRITE ${WORK_DIR}/tiny.yaml "schema_version: 1
experiment: export
seed: 3
output_dir: ${WORK_DIR}/results
datasets:
  tiny: {generate: {split: standard, subset: test, count: 4, width: 96, height: 64}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 2, rounds: 8, recall_at: [4, 8]}
vision: {type: blind}
policies:
  - {label: First unknown, path: build/libcurio_policy_first_unknown.so}
  - {label: MLP scored, path: build/libcurio_policy_mlp_scored.so}
")
set(ENV{CURIO_CACHE_DIR} ${WORK_DIR}/cache)
run(${prefix}/bin/curio-run ${WORK_DIR}/tiny.yaml --quiet)
run(${prefix}/bin/curio-run --list-plugins)
if(NOT last_output MATCHES "policy +random")
  message(FATAL_ERROR "installed curio-run does not list its plug-ins:\n${last_output}")
endif()
file(READ ${WORK_DIR}/results/export/manifest.json manifest)
if(NOT manifest MATCHES "\"name\": \"first_unknown\"")
  message(FATAL_ERROR "manifest does not name the out-of-tree policy:\n${manifest}")
endif()
if(NOT manifest MATCHES "\"name\": \"mlp_scored\"")
  message(FATAL_ERROR "manifest does not name the out-of-tree nn policy:\n${manifest}")
endif()
file(READ ${WORK_DIR}/results/export/mlp_scored/tiny/fold_00.csv nn_csv)
if(NOT nn_csv MATCHES ",answer,")
  message(FATAL_ERROR "the out-of-tree nn policy got no valid answer:\n${nn_csv}")
endif()
# A plug-in that uses a symbol it does not link fails when it is built, not when loaded.
file(MAKE_DIRECTORY ${WORK_DIR}/unlinked)
file(WRITE ${WORK_DIR}/unlinked/CMakeLists.txt "cmake_minimum_required(VERSION 3.20)
project(unlinked LANGUAGES CXX)
find_package(curio 2 REQUIRED)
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
