// SPDX-License-Identifier: MIT
// summary.json and the summary of a results directory (curio/engine/results/summary.hpp).
#include <curio/engine/results/summary.hpp>

#include <cmath>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/text_escape.hpp>
#include <curio/engine/rollout/question_bound.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>

#include "engine/results/csv_rows.hpp"

namespace curio {
namespace {

const std::string kAuc = Metric::auc().name();

}  // namespace

const Statistic* find_statistic(const std::vector<SummaryEntry>& entries, const std::string& policy,
                                const std::string& dataset, const std::string& metric) {
  for (const auto& e : entries)
    if (e.policy == policy && e.dataset == dataset && e.metric == metric) return &e.stat;
  return nullptr;
}

std::string lead_mark(const std::vector<SummaryEntry>& entries, const std::vector<Comparison>& cmp,
                      const std::vector<std::string>& policies, const std::string& policy,
                      const std::string& dataset, const std::string& metric) {
  if (cmp.empty()) return "";
  const std::string* lead = nullptr;
  const std::string* second = nullptr;
  double a = -1, b = -1;
  for (const auto& p : policies) {
    const Statistic* st = find_statistic(entries, p, dataset, metric);
    if (!st || st->n == 0) continue;
    if (st->mean > a)
      second = lead, b = a, lead = &p, a = st->mean;
    else if (st->mean > b)
      second = &p, b = st->mean;
  }
  if (!lead || !second || *lead != policy) return "";
  for (const auto& c : cmp)
    if (c.split == dataset && c.metric == metric &&
        ((c.policy == *lead && c.baseline == *second) ||
         (c.policy == *second && c.baseline == *lead)))
      return c.p_value >= 0.05 ? "†" : "";
  return "";
}

bool has_bound(const std::vector<SummaryEntry>& entries) {
  for (const auto& e : entries)
    if (Metric::parse(e.metric).value_or(Metric{}).of == Metric::Of::bound) return true;
  return false;
}

const Statistic* question_bound_cell(const std::vector<SummaryEntry>& entries,
                                     const std::vector<std::string>& policies,
                                     const std::string& dataset, const std::string& metric,
                                     bool blind) {
  const Statistic* best = nullptr;
  for (const auto& p : policies) {
    const Statistic* st = find_statistic(
        entries, p, dataset, Metric::parse(metric).value_or(Metric{}).of_bound(blind).name());
    if (st && st->n > 0 && (!best || st->mean > best->mean)) best = st;
    if (blind && best) break;
  }
  return best;
}

bool is_bound_metric(const std::string& metric) {
  const std::optional<Metric> m = Metric::parse(metric);
  return m && m->about_bound();
}

std::vector<SummaryEntry> summarize(const std::string& policy, const std::string& dataset,
                                    const std::vector<FoldCurves>& folds,
                                    const std::vector<int>& recall_at, int n_failed,
                                    const std::vector<int>& fold_ids) {
  std::vector<SummaryEntry> out;
  auto id = [&](size_t i) { return fold_ids.empty() ? static_cast<int>(i) : fold_ids[i]; };
  auto add = [&](const std::string& metric, const std::vector<int>& ids,
                 const std::vector<double>& values) {
    SummaryEntry e;
    e.policy = policy;
    e.dataset = dataset;
    e.metric = metric;
    e.stat = statistic(values);
    e.n_failed = n_failed;
    e.folds = ids;
    e.values = values;
    out.push_back(std::move(e));
  };
  std::vector<int> all;
  for (size_t i = 0; i < folds.size(); ++i) all.push_back(id(i));
  for (int k : recall_at) {
    std::vector<double> v;
    for (const auto& f : folds) v.push_back(curio::recall_at(f, k));
    add(Metric::recall_at(k).name(), all, v);
  }
  std::vector<double> auc, vr;
  std::vector<int> vr_ids;
  for (size_t i = 0; i < folds.size(); ++i) {
    auc.push_back(recall_auc(folds[i]));
    if (!folds[i].recognition.empty()) {
      vr.push_back(folds[i].recognition.back().accuracy);
      vr_ids.push_back(id(i));
    }
  }
  add(Metric::auc().name(), all, auc);
  add(Metric::recognition().name(), vr_ids, vr);
  return out;
}

std::vector<Comparison> compare_policies(const std::vector<SummaryEntry>& entries,
                                         const std::vector<std::string>& policies) {
  std::vector<Comparison> out;
  for (size_t b = 0; b < policies.size(); ++b)
    for (size_t p = b + 1; p < policies.size(); ++p)
      for (const SummaryEntry& x : entries) {
        if (x.policy != policies[p] || is_bound_metric(x.metric)) continue;
        for (const SummaryEntry& y : entries) {
          if (y.policy != policies[b] || y.dataset != x.dataset || y.metric != x.metric) continue;
          Comparison c{policies[p], policies[b], x.dataset, x.metric};
          std::vector<double> diff;
          for (size_t i = 0; i < x.folds.size(); ++i)
            for (size_t j = 0; j < y.folds.size(); ++j)
              if (x.folds[i] == y.folds[j]) {
                diff.push_back(x.values[i] - y.values[j]);
                c.wins += x.values[i] > y.values[j] ? 1 : 0;
              }
          c.n = static_cast<int>(diff.size());
          for (double v : diff) c.mean_diff += v / static_cast<double>(diff.size());
          c.p_value = wilcoxon_signed_rank(diff).p_value;
          out.push_back(c);
        }
      }
  return out;
}

std::string summary_json(const std::string& experiment, const std::vector<SummaryEntry>& entries,
                         const std::vector<Comparison>& comparisons) {
  nlohmann::ordered_json j;
  j["schema_version"] = kResultsSchemaVersion;
  j["experiment"] = experiment;
  j["results"] = nlohmann::ordered_json::array();
  for (const auto& e : entries) {
    nlohmann::ordered_json r;
    r["policy"] = e.policy;
    r["split"] = e.dataset;
    r["metric"] = e.metric;
    r["mean"] = e.stat.mean;
    r["std"] = e.stat.std;
    r["ci95"] = e.stat.ci95;
    r["n"] = e.stat.n;
    r["n_failed"] = e.n_failed;
    r["folds"] = e.folds;
    r["values"] = e.values;
    j["results"].push_back(r);
  }
  j["comparisons"] = nlohmann::ordered_json::array();
  for (const auto& c : comparisons) {
    nlohmann::ordered_json r;
    r["policy"] = c.policy;
    r["baseline"] = c.baseline;
    r["split"] = c.split;
    r["metric"] = c.metric;
    r["mean_diff"] = c.mean_diff;
    r["wins"] = c.wins;
    r["n"] = c.n;
    r["p_value"] = c.p_value;
    r["test"] = "wilcoxon_signed_rank";
    j["comparisons"].push_back(r);
  }
  return j.dump(2) + "\n";
}

std::vector<Comparison> read_summary_comparisons(const std::string& path) {
  std::vector<Comparison> out;
  try {
    const auto j = nlohmann::json::parse(read_file(path));
    for (const auto& r : j.value("comparisons", nlohmann::json::array())) {
      Comparison c;
      c.policy = r.at("policy").get<std::string>();
      c.baseline = r.at("baseline").get<std::string>();
      c.split = r.at("split").get<std::string>();
      c.metric = r.at("metric").get<std::string>();
      c.mean_diff = r.at("mean_diff").get<double>();
      c.wins = r.at("wins").get<int>();
      c.n = r.at("n").get<int>();
      c.p_value = r.at("p_value").get<double>();
      if (!(c.p_value >= 0 && c.p_value <= 1) || c.n < 0)
        throw ConfigError(path + ": comparisons: p_value outside [0, 1] or negative n");
      out.push_back(c);
    }
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": not a curio summary.json: " + e.what());
  }
  return out;
}

namespace {

// summary.json's results[index], as written; nlohmann's exceptions say what is missing.
SummaryEntry summary_entry(const nlohmann::json& r, const std::string& path, size_t index) {
  SummaryEntry e;
  e.policy = r.at("policy").get<std::string>();
  e.dataset = r.at("split").get<std::string>();
  e.metric = r.at("metric").get<std::string>();
  e.stat.mean = r.at("mean").get<double>();
  e.stat.std = r.at("std").get<double>();
  e.stat.ci95 = r.at("ci95").get<double>();
  e.stat.n = r.at("n").get<int>();
  e.n_failed = r.value("n_failed", 0);
  if (r.contains("folds")) {
    e.folds = r.at("folds").get<std::vector<int>>();
    e.values = r.at("values").get<std::vector<double>>();
    if (e.folds.size() != e.values.size())
      throw ConfigError(path + ": results[" + std::to_string(index) +
                        "]: \"folds\" and \"values\" differ in length");
  }
  return e;
}

// Refuses an entry no run can have written: values out of range, or statistics that its
// own per-fold values contradict. `has_values`: the entry lists them.
void check_summary_entry(const SummaryEntry& e, bool has_values, const std::string& path,
                         size_t index) {
  // Every metric is a recall or an accuracy, a fraction; a share of the bound is a
  // ratio of two, above 1 only where a policy beat a bound that is not exact.
  const double top = Metric::parse(e.metric).value_or(Metric{}).of == Metric::Of::share ? 1e6 : 1.0;
  for (double v : e.values)
    if (!std::isfinite(v) || v < 0 || v > top)
      throw ConfigError(path + ": results[" + std::to_string(index) +
                        "]: a per-fold value outside [0, " + format_fixed(top, 0) + "]");
  // Every metric is a recall or an accuracy: a fraction, its spread at most 1.
  const std::string at = path + ": results[" + std::to_string(index) + "] (" + e.policy + ", " +
                         e.dataset + ", " + e.metric + ")";
  auto in = [&](double v, double lo, double hi, const char* field) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw ConfigError(at + ": " + field + " " + format_general(v) + " is outside [" +
                        format_fixed(lo, 0) + ", " + format_fixed(hi, 0) + "]");
  };
  in(e.stat.mean, 0.0, top, "mean");
  in(e.stat.std, 0.0, top, "std");
  in(e.stat.ci95, 0.0, 1e6, "ci95");
  if (e.stat.n < 0 || e.n_failed < 0) throw ConfigError(at + ": negative n or n_failed");
  // The statistics are those of the per-fold values: a table never prints a mean that
  // the file's own folds contradict (a hand edit, or a summary of other folds).
  if (has_values) {
    const Statistic st = statistic(e.values);
    const double tol = 1e-9 * std::max(1.0, std::fabs(st.mean));
    if (e.stat.n != static_cast<int>(e.values.size()) || std::fabs(st.mean - e.stat.mean) > tol ||
        std::fabs(st.std - e.stat.std) > tol)
      throw ConfigError(at + ": mean " + format_general(e.stat.mean) + " (n " +
                        std::to_string(e.stat.n) + ") disagrees with its per-fold values (mean " +
                        format_general(st.mean) + ", n " + std::to_string(e.values.size()) +
                        "); the file was edited or damaged: redraw it from the fold files "
                        "(curio-report --recompute)");
  }
}

}  // namespace

std::vector<SummaryEntry> read_summary_json(const std::string& path) {
  const std::string bytes = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": invalid JSON: " + e.what());
  }
  std::vector<SummaryEntry> out;
  try {
    for (const auto& r : j.at("results")) {
      SummaryEntry e = summary_entry(r, path, out.size());
      check_summary_entry(e, r.contains("values"), path, out.size());
      out.push_back(std::move(e));
    }
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": not a curio summary.json: " + e.what());
  }
  return out;
}

namespace {

/// "bound R@K", "bound AUC", the same with "blind bound ", and "share R@K" of one
/// (policy, dataset), from its folds' curves and bound files.
std::vector<SummaryEntry> bound_entries(const std::string& policy, const std::string& dataset,
                                        const std::vector<FoldCurves>& curves,
                                        const std::vector<std::vector<ImageBound>>& bounds,
                                        const std::vector<int>& recall_at, int failed,
                                        const std::vector<int>& ids) {
  std::vector<SummaryEntry> out;
  for (const bool blind : {false, true}) {
    std::vector<FoldCurves> b;
    for (size_t i = 0; i < bounds.size(); ++i)
      b.push_back(bound_curves(bounds[i], curves[i].rounds(), blind));
    for (SummaryEntry e : summarize(policy, dataset, b, recall_at, failed, ids)) {
      const Metric m = Metric::parse(e.metric).value_or(Metric{});
      if (m.kind == Metric::Kind::recognition) continue;
      e.metric = m.of_bound(blind).name();
      out.push_back(std::move(e));
    }
    if (blind) continue;
    for (int k : recall_at) {
      std::vector<double> share;
      for (size_t i = 0; i < curves.size(); ++i) {
        const double top = curio::recall_at(b[i], k);
        share.push_back(top > 0 ? curio::recall_at(curves[i], k) / top : 1.0);
      }
      SummaryEntry e;
      e.policy = policy;
      e.dataset = dataset;
      e.metric = Metric::recall_at(k).share().name();
      e.stat = statistic(share);
      e.n_failed = failed;
      e.folds = ids;
      e.values = share;
      out.push_back(std::move(e));
    }
  }
  return out;
}

}  // namespace

DirectorySummary summarize_directory(const std::string& results_dir,
                                     const std::vector<std::string>& policies,
                                     const std::vector<std::string>& datasets,
                                     const std::vector<FoldShape>& shapes, int folds,
                                     const std::vector<int>& recall_at,
                                     const std::vector<std::string>& replicates) {
  namespace fs = std::filesystem;
  if (shapes.size() != datasets.size())
    throw Error("summarize_directory: " + std::to_string(shapes.size()) + " fold shapes for " +
                std::to_string(datasets.size()) + " datasets");
  DirectorySummary out;
  for (const auto& policy : policies)
    for (size_t d_index = 0; d_index < datasets.size(); ++d_index) {
      const std::string& dataset = datasets[d_index];
      std::vector<FoldCurves> curves;
      std::vector<int> ids;
      std::vector<std::vector<ImageBound>> bounds;  // one per fold read, while every fold has one
      bool all_bounds = true;
      int failed = 0;
      for (size_t r = 0; r < replicates.size(); ++r)
        for (int f = 0; f < folds; ++f) {
          const fs::path dir = unit_directory(results_dir, policy, dataset, replicates[r]);
          ++out.units;
          const fs::path csv = dir / fold_file_name(f);
          if (!fs::exists(csv)) {
            ++failed;
            if (out.first_failure.empty()) {
              const fs::path error = dir / fold_error_name(f);
              std::string why = fs::exists(error) ? read_file(error.string()) : "no output";
              while (!why.empty() && why.back() == '\n') why.pop_back();
              out.first_failure = policy + " on " + dataset +
                                  (replicates[r].empty() ? "" : " " + replicates[r]) + " fold " +
                                  std::to_string(f) + ": " + why;
            }
            continue;
          }
          curves.push_back(read_complete_fold(dir.string(), f, shapes[d_index]));
          ids.push_back(static_cast<int>(r) * folds + f);
          const fs::path bound = dir / bound_file_name(f);
          all_bounds = all_bounds && fs::exists(bound);
          if (all_bounds) {
            bounds.push_back(read_bound_csv(bound.string()));
            if (bounds.back().size() != curves.back().recall.size())
              throw ConfigError(bound.string() + ": holds " + std::to_string(bounds.back().size()) +
                                " images, but its fold has " +
                                std::to_string(curves.back().recall.size()));
          }
        }
      out.failed += failed;
      auto s = summarize(policy, dataset, curves, recall_at, failed, ids);
      out.entries.insert(out.entries.end(), s.begin(), s.end());
      // Runs written before the bound existed have no bound files: no bound rows then.
      if (all_bounds && !curves.empty()) {
        const auto b = bound_entries(policy, dataset, curves, bounds, recall_at, failed, ids);
        out.entries.insert(out.entries.end(), b.begin(), b.end());
      }
    }
  out.comparisons = compare_policies(out.entries, policies);
  return out;
}

}  // namespace curio
