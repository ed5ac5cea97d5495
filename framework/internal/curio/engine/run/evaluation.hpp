// SPDX-License-Identifier: MIT
// curio/engine/run/evaluation.hpp: the paper's evaluation protocol (section 5.2) over every
// policy x dataset x fold of an experiment, and its results files.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/run_errors.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/run/process_group.hpp>
#include <curio/engine/run/reporter.hpp>

namespace curio {

struct RunOptions {
  int threads = -1;      ///< -1: the experiment's `threads`; 0: one per core
  bool progress = true;  ///< a progress line per finished fold, with ETA
  /// Skip the units already on disk. The directory must hold results of the same
  /// configuration (computation hash) and code; otherwise an error, unless `force`.
  bool resume = false;
  /// Replace an earlier curio results directory. With `resume`: continue it when it
  /// matches, replace it when it does not.
  bool force = false;
  /// Run only the units u with u % shard_count == shard_index (fixed unit order), and write
  /// no summary: `curio-report --merge` joins the shards' directories.
  int shard_index = 0;
  int shard_count = 1;
  /// The processes sharing this run (mpirun): each runs every size()-th unit, rank 0 owns
  /// the directory and writes the summary; the bytes equal a one-process run's. Null: one.
  ProcessGroup* group = nullptr;
  /// Called after the built-in reporters, in this order (curio/engine/run/reporter.hpp).
  std::vector<std::shared_ptr<RunReporter>> extra_reporters;
  /// When it becomes true, no further unit starts: the running ones finish and are written,
  /// then run_experiment throws RunInterrupted (curio.run's Ctrl-C; `resume` continues).
  const std::atomic<bool>* stop = nullptr;
};

/// Runs every (policy, dataset, fold) unit, in parallel, and has its reporters write
/// <output_dir>/<experiment>/: run.json (the configuration and its hash, first),
/// <policy>/<dataset>/fold_NN.csv (+ recognition, bound) as each unit finishes, then
/// summary.json, manifest.json, tables and plots computed from the fold files on disk (so a
/// resumed run writes the bytes of an uninterrupted one). A failed fold is recorded in
/// fold_NN.error and the run goes on. The directory is locked for the run
/// (curio/engine/files/output_dir.hpp). Returns the number of failed folds; throws curio::Error,
/// writing no summary, when every fold failed.
int run_experiment(const Experiment& experiment, const RunOptions& options);

}  // namespace curio
