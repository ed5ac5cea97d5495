# SPDX-License-Identifier: MIT
# The fuzz targets, two ways.
# - With CURIO_BUILD_FUZZERS (clang; scripts/fuzz.sh): libFuzzer executables. The top-level
#   CMakeLists.txt already compiles everything (framework and plug-ins too) with coverage and
#   ASan/UBSan, so a finding deep in curio_core is caught where it happens; only these
#   executables link libFuzzer's main().
# - With the test suite (any compiler): <target>_replay, the same target with replay_main.cpp,
#   and a test fuzz_replay.<target> that runs it once over the seed corpus and every crash
#   the fuzzer ever found (fuzz/regressions/<target>/). A fixed crash stays fixed.
set(curio_fuzz_targets fuzz_experiment fuzz_scene_program fuzz_import fuzz_checkpoint
                       fuzz_fold_csv)
foreach(target ${curio_fuzz_targets})
  set(variants)
  if(CURIO_BUILD_FUZZERS)
    add_executable(${target} ${target}.cpp fuzz_util.hpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    list(APPEND variants ${target})
  endif()
  if(CURIO_BUILD_TESTS)
    add_executable(${target}_replay ${target}.cpp fuzz_util.hpp replay_main.cpp)
    list(APPEND variants ${target}_replay)
    set(inputs)
    foreach(dir corpus regressions)
      if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${target})
        list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${target})
      endif()
    endforeach()
    add_test(NAME fuzz_replay.${target} COMMAND ${target}_replay ${inputs})
    set_tests_properties(fuzz_replay.${target} PROPERTIES TIMEOUT 300)
  endif()
  foreach(exe ${variants})
    target_link_libraries(${exe} PRIVATE curio_engine)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    if(target STREQUAL "fuzz_checkpoint")
      # The learned policy is header-only: built into the target, its checkpoint reader runs
      # without dlopen, so sanitizer reports keep their symbols.
      target_link_libraries(${exe} PRIVATE curio_learned)
    endif()
  endforeach()
endforeach()
if(NOT CURIO_BUILD_FUZZERS)
  return()
endif()

# Regenerates fuzz/corpus/fuzz_checkpoint/ (learned.ckpt is 1 MB, far too big for a seed).
add_executable(fuzz_make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(fuzz_make_checkpoint_seeds PRIVATE curio_engine curio_learned)
set_target_properties(fuzz_make_checkpoint_seeds PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

add_custom_target(curio_fuzzers DEPENDS ${curio_fuzz_targets})
