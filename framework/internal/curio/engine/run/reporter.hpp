// SPDX-License-Identifier: MIT
// curio/engine/run/reporter.hpp: what watches a run of the evaluation protocol and writes its
// results. run_experiment() (curio/engine/run/evaluation.hpp) plays the units; the files of a
// results directory and the progress lines all come from reporters, which it calls in a
// fixed order: the built-in ones (fold files, run.json, summary.json, manifest.json, the
// report, progress lines), then those of RunOptions::extra_reporters.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/results/summary.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/schema.hpp>

namespace curio {

/// One (policy, dataset, fold) of the protocol and where its files go.
struct RunUnit {
  int policy = 0;   ///< index into Experiment::policies
  int dataset = 0;  ///< index into Experiment::evaluate
  int fold = 0;
  int replicate = 0;  ///< index into Experiment::seeds
  uint64_t seed = 0;
  std::string policy_label, dataset_name;
  std::filesystem::path dir;  ///< <out>/<policy>/<dataset>[/seed_<s>]

  std::filesystem::path csv() const;          ///< fold_NN.csv: its presence marks a finished unit
  std::filesystem::path recognition() const;  ///< fold_NN_recognition.csv
  std::filesystem::path bound() const;        ///< fold_NN_bound.csv
  std::filesystem::path error() const;        ///< fold_NN.error: why it failed
};

/// The results directory is claimed (locked, overwrite rules applied); no unit has run.
struct RunStart {
  const Experiment& experiment;
  std::filesystem::path results_dir;
  const nlohmann::ordered_json& run_record;  ///< what the results are computed from (run.json)
};

/// A unit has finished or failed.
struct UnitDone {
  const RunUnit& unit;
  std::string error{};           ///< empty when it finished
  double recall = 0.0;           ///< R@T of a finished unit (T: protocol.rounds)
  int rounds = 0;                ///< T
  double seconds = 0.0;          ///< the unit's wall time
  double elapsed_seconds = 0.0;  ///< since the run started
  int finished = 0;              ///< units this process has done, this one included
  int total = 0;                 ///< units this process runs
  /// The unit's files now on disk: its fold, recognition and bound CSVs, or its .error.
  std::vector<std::filesystem::path> files{};
};

/// Every unit of the run (of a shard: of the shard) is done, and not every one failed.
struct RunEnd {
  const Experiment& experiment;
  std::filesystem::path results_dir;
  /// Computed from the fold files on disk (never from memory), so a resumed run sees what
  /// an uninterrupted one does. Null for a shard, which is summarised when merged.
  const DirectorySummary* summary = nullptr;
  int units = 0;        ///< the units of this run (of this shard)
  int failed = 0;       ///< of them, those without a fold CSV
  std::string shard{};  ///< "I/N" for a shard, else empty
  std::string started_utc{}, finished_utc{};
  double wall_seconds = 0.0;
  int threads = 0;  ///< worker threads of this process
  int processes = 1;
};

/// Hooks of a run; every one does nothing unless overridden. on_run_start and on_run_end
/// run on the process that owns the results directory (rank 0); the unit hooks on the
/// process that ran the unit. What on_run_start or on_run_end throws stops the run.
class RunReporter {
 public:
  virtual ~RunReporter() = default;
  virtual void on_run_start(const RunStart&) {}
  /// The unit's episode as it was played, on the worker thread that played it and
  /// concurrently with other units. What it throws fails the unit (a fold_NN.error).
  virtual void on_unit_played(const RunUnit&, const EpisodeLog&, const AttributeSchema&) {}
  /// After the unit's files are written; one call at a time, in the order units finish.
  /// What it throws fails the run once every unit has run.
  virtual void on_unit_done(const UnitDone&) {}
  /// Not called when every fold failed: the run throws RunFailed instead.
  virtual void on_run_end(const RunEnd&) {}
};

}  // namespace curio
