# SPDX-License-Identifier: MIT
# libFuzzer targets, run by scripts/fuzz.sh. The top-level CMakeLists.txt already compiles
# everything (framework and plug-ins too) with coverage and ASan/UBSan, so a finding deep in
# curio_core is caught where it happens; only these executables link libFuzzer's main().
set(curio_fuzz_targets fuzz_experiment fuzz_scene_program fuzz_import fuzz_checkpoint
                       fuzz_fold_csv)
foreach(target ${curio_fuzz_targets})
  add_executable(${target} ${target}.cpp fuzz_util.hpp)
  target_link_libraries(${target} PRIVATE curio_engine)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
# The learned policy is header-only: built into the fuzzer, its checkpoint reader runs without
# dlopen, so sanitizer reports keep their symbols.
target_include_directories(fuzz_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policies/learned)

# Regenerates fuzz/corpus/fuzz_checkpoint/ (learned.ckpt is 1 MB, far too big for a seed).
add_executable(fuzz_make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(fuzz_make_checkpoint_seeds PRIVATE curio_engine)
target_include_directories(fuzz_make_checkpoint_seeds
                           PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policies/learned)
set_target_properties(fuzz_make_checkpoint_seeds PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

add_custom_target(curio_fuzzers DEPENDS ${curio_fuzz_targets})
