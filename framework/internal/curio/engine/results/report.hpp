// SPDX-License-Identifier: MIT
// curio/engine/results/report.hpp: tables, plots and an HTML page drawn from a results directory's
// files alone (manifest.json, summary.json and the fold CSVs), never by re-running.
#pragma once

#include <string>
#include <vector>

namespace curio {

struct ReportOptions {
  bool tables = true;
  bool plots = true;
  /// Re-summarise summary.json from the fold files first (after an edit or a repair).
  bool recompute = false;
};

/// Writes table.md, table.tex, recall_vs_round_<dataset>.{png,svg},
/// recognition_<dataset>.{png,svg} and report.html into `results_dir`. Returns the files
/// written. Throws ConfigError naming the file when an input is missing or malformed.
std::vector<std::string> write_report(const std::string& results_dir, const ReportOptions& options);

/// Joins the directories of `curio-run --shard I/N` runs (every shard exactly once, all of
/// one configuration: equal computation hashes, else an error) into `out_dir` (new or
/// empty): their fold files, then summary.json, manifest.json (with "merged_from") and the
/// report, which equal those of one unsharded run. Returns the files written by the report.
std::vector<std::string> merge_shards(const std::string& out_dir,
                                      const std::vector<std::string>& shard_dirs,
                                      const ReportOptions& options);

}  // namespace curio
