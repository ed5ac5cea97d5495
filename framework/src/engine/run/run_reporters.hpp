// SPDX-License-Identifier: MIT
// engine/run/run_reporters.hpp: the reporters run_experiment() installs, in this order: the
// fold files of each unit, run.json, summary.json, manifest.json, the report (tables,
// plots, report.html) and the progress lines (curio/engine/run/reporter.hpp).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <curio/engine/results/report.hpp>
#include <curio/engine/run/reporter.hpp>

namespace curio {

/// Calls every reporter of a run in order. Unit hooks on worker threads: on_unit_played
/// concurrently, on_unit_done one at a time (the caller serialises it).
class RunReporters {
 public:
  void add(std::shared_ptr<RunReporter> reporter);
  void run_start(const RunStart& start) const;
  void unit_played(const RunUnit& unit, const EpisodeLog& log, const AttributeSchema& schema) const;
  void unit_done(const UnitDone& done) const;
  void run_end(const RunEnd& end) const;

 private:
  std::vector<std::shared_ptr<RunReporter>> reporters_;
};

/// The logger of the engine's messages ("curio.engine", else the default one).
std::shared_ptr<spdlog::logger> engine_log();
/// "0:01:05": a duration for the progress lines.
std::string hms(double seconds);

/// The unit's files, whole when it ends: recognition and bound first, the fold CSV last
/// (its presence marks a finished unit, so a resume after a kill keeps only whole units).
class FoldFilesReporter final : public RunReporter {
 public:
  void on_unit_played(const RunUnit& unit, const EpisodeLog& log,
                      const AttributeSchema& schema) override;
};

/// run.json, first: what the results are computed from (configuration, code, inputs).
class RunRecordReporter final : public RunReporter {
 public:
  void on_run_start(const RunStart& start) override;
};

/// summary.json, from the summary of the fold files on disk (not for a shard).
class SummaryReporter final : public RunReporter {
 public:
  void on_run_end(const RunEnd& end) override;
};

/// manifest.json: `base` (the run record plus where and with what it ran) completed at
/// the end with the times, the thread count and the failed folds.
class ManifestReporter final : public RunReporter {
 public:
  explicit ManifestReporter(nlohmann::ordered_json base) : manifest_(std::move(base)) {}
  void on_run_end(const RunEnd& end) override;

 private:
  nlohmann::ordered_json manifest_;
};

/// Tables, plots and report.html, drawn from the results directory's files (not for a shard).
class ReportReporter final : public RunReporter {
 public:
  explicit ReportReporter(ReportOptions options) : options_(options) {}
  void on_run_end(const RunEnd& end) override;

 private:
  ReportOptions options_;
};

/// A line per finished unit with its R@T and the ETA (with `unit_lines`), and the closing
/// line that says where the results are.
class ProgressReporter final : public RunReporter {
 public:
  explicit ProgressReporter(bool unit_lines) : unit_lines_(unit_lines) {}
  void on_unit_done(const UnitDone& done) override;
  void on_run_end(const RunEnd& end) override;

 private:
  bool unit_lines_;
};

}  // namespace curio
