// SPDX-License-Identifier: MIT
// curio/engine/sweep/sweep.hpp: an experiment with a `sweep:` section, run once per value of its
// key, and the table that compares the runs (how curio's measured defaults are chosen, on
// validation data only).
#pragma once

#include <string>
#include <vector>

#include <curio/engine/run/evaluation.hpp>
#include <curio/engine/training/trainer.hpp>

namespace curio {

/// Runs `file` (with `overrides`) once per sweep value v, as if given
/// `--set <key>=v --set output_dir=<output_dir>/<experiment> --set experiment=<slug(v)>`,
/// so every run is an ordinary results directory with its own overwrite, resume and shard
/// rules. Then writes <output_dir>/<experiment>/sweep.json and sweep.md: the sweep metric
/// per value, policy and dataset (mean and 95% interval over folds), and the best value of
/// each. Returns the number of failed folds over all runs.
int run_sweep(const std::string& file, const std::vector<std::string>& overrides,
              const RunOptions& options);

/// The same for curio-train: one training per value, each with --set <key>=v, its training
/// directory <output_dir>/<experiment>/<run>_training and its checkpoint
/// <output_dir>/<experiment>/<run>.ckpt. Then sweep.json and sweep.md there: each value's
/// best validation R@T (what picks a checkpoint) and its episode. The metric must be R@T.
/// Returns the summary of the best value's training (or of the run that stopped early).
TrainSummary train_sweep(const std::string& file, const std::vector<std::string>& overrides,
                         const TrainOptions& options);

/// The directory name of a value's run: `<last key part>_<value>`, with every character
/// outside [A-Za-z0-9._-] replaced by '_'.
std::string sweep_run_name(const std::string& key, const std::string& value);

}  // namespace curio
