// SPDX-License-Identifier: MIT
// curio/engine/results/summary.hpp: summary.json (docs/results-format.md): each (policy,
// dataset, metric) over its folds, the paired comparisons, and the summary of a results
// directory from its fold files alone.
#pragma once

#include <string>
#include <vector>

#include <curio/engine/results/fold_files.hpp>
#include <curio/engine/rollout/metrics.hpp>

namespace curio {

/// Summary metrics of the bound carry these prefixes ("bound R@50", "blind bound AUC") and
/// the policy's share of it "share R@50" (R@K over bound R@K per fold); comparisons skip them.
bool is_bound_metric(const std::string& metric);

/// One cell of summary.json.
struct SummaryEntry {
  std::string policy;
  std::string dataset;
  std::string metric;  ///< R@K, AUC, VR@final
  Statistic stat;
  int n_failed = 0;
  std::vector<int> folds;      ///< the folds that have a value, ascending
  std::vector<double> values;  ///< the metric of each of those folds
};

/// The statistic of (policy, dataset, metric) in `entries`; null when there is none.
const Statistic* find_statistic(const std::vector<SummaryEntry>& entries, const std::string& policy,
                                const std::string& dataset, const std::string& metric);

/// Whether a summary holds bound metrics (a run of this version; older ones do not).
bool has_bound(const std::vector<SummaryEntry>& entries);
/// The table's bound cell for (dataset, metric R@K or AUC): the highest of the policies'
/// own bounds, or with `blind` the blind bound (the same for every policy). Null when none.
const Statistic* question_bound_cell(const std::vector<SummaryEntry>& entries,
                                     const std::vector<std::string>& policies,
                                     const std::string& dataset, const std::string& metric,
                                     bool blind);

/// A paired comparison of two policies on one split and metric over the folds both have
/// (the folds share seeds, so fold f of each starts from the same visual system).
struct Comparison {
  std::string policy, baseline, split, metric;
  double mean_diff = 0.0;  ///< mean over paired folds of policy - baseline
  int wins = 0;            ///< folds where policy > baseline
  int n = 0;               ///< paired folds
  double p_value = 1.0;    ///< two-sided, Wilcoxon signed-rank, exact
};
/// "†" on the leader of a column (dataset, metric) whose lead over the runner-up is not
/// significant (paired Wilcoxon signed-rank over folds, p >= 0.05); "" for every other
/// cell, and without comparisons. Every table (Markdown, LaTeX, HTML) marks through this.
std::string lead_mark(const std::vector<SummaryEntry>& entries, const std::vector<Comparison>& cmp,
                      const std::vector<std::string>& policies, const std::string& policy,
                      const std::string& dataset, const std::string& metric);

/// Every pair of policies (the later-listed one as `policy`), per split and metric.
std::vector<Comparison> compare_policies(const std::vector<SummaryEntry>& entries,
                                         const std::vector<std::string>& policies);

/// R@K for each K, AUC and VR@final of one (policy, dataset) from its folds.
/// `fold_ids[i]` names the fold of `folds[i]` (default 0, 1, ...).
std::vector<SummaryEntry> summarize(const std::string& policy, const std::string& dataset,
                                    const std::vector<FoldCurves>& folds,
                                    const std::vector<int>& recall_at, int n_failed,
                                    const std::vector<int>& fold_ids = {});

/// summary.json: "results" (each with its per-fold values) and "comparisons".
std::string summary_json(const std::string& experiment, const std::vector<SummaryEntry>& entries,
                         const std::vector<Comparison>& comparisons = {});

/// The summary of a results directory from its fold files alone, in the fixed order of
/// `policies` (labels) x `datasets` x folds. A fold without its CSV counts as failed; the
/// text of the first such fold's .error file is kept for the message of a run that failed
/// whole. curio-run, a resumed run and a merge of shards all summarise through this, so
/// they write the same bytes.
struct DirectorySummary {
  std::vector<SummaryEntry> entries;
  std::vector<Comparison> comparisons;
  int units = 0;
  int failed = 0;
  std::string first_failure;  ///< "<policy> on <dataset> fold N: <error>"
};
/// With several seeds every (policy, dataset) has one sub-directory per seed
/// (`replicates`, from replicate_directories()); the summary then spans seeds x folds, and
/// comparisons pair unit (seed, fold) with the same unit.
/// `shapes[d]` is what each fold of `datasets[d]` must hold (read_complete_fold).
DirectorySummary summarize_directory(const std::string& results_dir,
                                     const std::vector<std::string>& policies,
                                     const std::vector<std::string>& datasets,
                                     const std::vector<FoldShape>& shapes, int folds,
                                     const std::vector<int>& recall_at,
                                     const std::vector<std::string>& replicates = {""});

std::vector<SummaryEntry> read_summary_json(const std::string& path);
/// The "comparisons" of a summary.json (empty for files written before they existed).
std::vector<Comparison> read_summary_comparisons(const std::string& path);

}  // namespace curio
