// SPDX-License-Identifier: MIT
// The built-in reporters of a run (engine/run/run_reporters.hpp).
#include "engine/run/run_reporters.hpp"

#include <cstdio>
#include <system_error>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/fold_files.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/summary.hpp>

namespace curio {
namespace fs = std::filesystem;

fs::path RunUnit::csv() const { return dir / fold_file_name(fold); }
fs::path RunUnit::recognition() const { return dir / recognition_file_name(fold); }
fs::path RunUnit::bound() const { return dir / bound_file_name(fold); }
fs::path RunUnit::error() const { return dir / fold_error_name(fold); }

void RunReporters::add(std::shared_ptr<RunReporter> reporter) {
  if (reporter) reporters_.push_back(std::move(reporter));
}

void RunReporters::run_start(const RunStart& start) const {
  for (const auto& r : reporters_) r->on_run_start(start);
}

void RunReporters::unit_played(const RunUnit& unit, const EpisodeLog& log,
                               const AttributeSchema& schema) const {
  for (const auto& r : reporters_) r->on_unit_played(unit, log, schema);
}

void RunReporters::unit_done(const UnitDone& done) const {
  for (const auto& r : reporters_) r->on_unit_done(done);
}

void RunReporters::run_end(const RunEnd& end) const {
  for (const auto& r : reporters_) r->on_run_end(end);
}

std::shared_ptr<spdlog::logger> engine_log() {
  auto l = spdlog::get("curio.engine");
  return l ? l : spdlog::default_logger();
}

std::string hms(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

void FoldFilesReporter::on_unit_played(const RunUnit& u, const EpisodeLog& log,
                                       const AttributeSchema& schema) {
  std::error_code ec;
  fs::remove(u.error(), ec);
  // The recognition file first: the fold CSV's presence marks a finished unit.
  write_file_atomic(u.recognition().string(), recognition_csv(log, u.fold));
  if (!log.bounds.empty()) write_file_atomic(u.bound().string(), bound_csv(log, u.fold));
  write_file_atomic(u.csv().string(), fold_csv(log, u.fold, schema));
}

void RunRecordReporter::on_run_start(const RunStart& start) {
  write_file_atomic((start.results_dir / "run.json").string(), start.run_record.dump(2) + "\n");
}

void SummaryReporter::on_run_end(const RunEnd& end) {
  if (!end.summary) return;
  write_file_atomic(
      (end.results_dir / "summary.json").string(),
      summary_json(end.experiment.name, end.summary->entries, end.summary->comparisons));
}

void ManifestReporter::on_run_end(const RunEnd& end) {
  // Assigning keys the base already holds keeps their place in the file.
  manifest_["threads"] = end.threads;
  manifest_["finished_utc"] = end.finished_utc;
  manifest_["wall_seconds"] = end.wall_seconds;
  manifest_["failed_folds"] = end.failed;
  write_file_atomic((end.results_dir / "manifest.json").string(), manifest_.dump(2) + "\n");
}

void ReportReporter::on_run_end(const RunEnd& end) {
  if (end.summary) write_report(end.results_dir.string(), options_);
}

void ProgressReporter::on_unit_done(const UnitDone& d) {
  if (!unit_lines_) return;
  const double eta = d.elapsed_seconds / d.finished * (static_cast<double>(d.total) - d.finished);
  if (d.error.empty())
    engine_log()->info("[{}/{}] {} on {} fold {}: R@{} {:.1f} ({:.1f} s), ETA {}", d.finished,
                       d.total, d.unit.policy_label, d.unit.dataset_name, d.unit.fold, d.rounds,
                       100 * d.recall, d.seconds, hms(eta));
  else
    engine_log()->error("[{}/{}] {} on {} fold {} FAILED: {}", d.finished, d.total,
                        d.unit.policy_label, d.unit.dataset_name, d.unit.fold, d.error);
}

void ProgressReporter::on_run_end(const RunEnd& end) {
  if (!end.shard.empty())
    engine_log()->info(
        "shard {} in {} ({} folds, {} failed); join the shards with "
        "curio-report --merge",
        end.shard, end.results_dir.string(), end.units, end.failed);
  else
    engine_log()->info("results in {} ({} folds, {} failed, {})", end.results_dir.string(),
                       end.units, end.failed, hms(end.wall_seconds));
}

}  // namespace curio
