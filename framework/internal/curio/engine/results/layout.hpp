// SPDX-License-Identifier: MIT
// curio/engine/results/layout.hpp: where a results directory keeps what (docs/results-format.md),
// in one place for every writer and reader (the curio Python package asks it too).
//
//   <results>/<label_directory(label)>/<dataset>/[seed_<s>/]fold_NN.csv      the fold's rounds
//                                                            fold_NN_recognition.csv
//                                                            fold_NN_bound.csv
//                                                            fold_NN.error  why it failed
//   <checkpoint>.json                                        a checkpoint's sidecar
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace curio {

/// The version of the results format (summary.json, run.json, manifest.json's schema_version).
inline constexpr int kResultsSchemaVersion = 1;

/// The folder of one unit's folds: <results>/<label_directory(label)>/<dataset>, then
/// <replicate> when the run has several seeds (replicate_directories).
std::filesystem::path unit_directory(const std::filesystem::path& results, const std::string& label,
                                     const std::string& dataset, const std::string& replicate = "");

/// "" for one seed (the layout of a one-seed run), else "seed_<s>" for each seed.
std::vector<std::string> replicate_directories(const std::vector<uint64_t>& seeds);

/// "fold_03.csv": the rounds of fold 3.
std::string fold_file_name(int fold);
/// "fold_03_recognition.csv": the visual system's accuracy between images.
std::string recognition_file_name(int fold);
/// "fold_03_bound.csv": the question bound of each image of a fold
/// (curio/engine/rollout/question_bound.hpp).
std::string bound_file_name(int fold);
/// "fold_03.error": why fold 3 failed; a fold has its CSV or this file, never both.
std::string fold_error_name(int fold);

/// "<checkpoint>.json": the sidecar curio-train writes beside a checkpoint (command, seed,
/// curves) and a run records among its inputs.
std::string checkpoint_sidecar(const std::string& checkpoint);

}  // namespace curio
