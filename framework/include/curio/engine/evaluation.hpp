// SPDX-License-Identifier: MIT
// curio/engine/evaluation.hpp: the paper's evaluation protocol (section 5.2) over every
// policy x dataset x fold of an experiment, and its results files.
#pragma once

#include <string>

#include <curio/engine/dataset.hpp>
#include <curio/engine/experiment.hpp>

namespace curio {

struct RunOptions {
  int threads = -1;       ///< -1: the experiment's `threads`; 0: one per core
  bool progress = true;   ///< a progress line per finished fold, with ETA
};

/// Where generated datasets and feature caches live: $CURIO_CACHE_DIR, else
/// $XDG_CACHE_HOME/curio, else ~/.cache/curio.
std::string cache_directory();

/// The dataset of a spec: loads `path` when it exists; otherwise renders it there (or in
/// the cache when no path is given) when the spec says how, else a located error.
Dataset materialize_dataset(const DatasetSpec& spec, bool require_images);

/// Runs every (policy, dataset, fold) unit, in parallel, and writes
/// <output_dir>/<experiment>/: manifest.json, <policy>/<dataset>/fold_NN.csv (+ recognition),
/// summary.json, table.md, table.tex. A failed fold is recorded in fold_NN.error and the
/// run goes on. Returns the number of failed folds.
int run_experiment(const Experiment& experiment, const RunOptions& options);

}  // namespace curio
