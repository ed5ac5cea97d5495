// SPDX-License-Identifier: MIT
// Results files (curio/engine/results/results.hpp).
#include <curio/engine/results/results.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/text_escape.hpp>
#include <curio/engine/rollout/question_bound.hpp>
#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>
#include <curio/io/bounded_read.hpp>

namespace curio {
namespace {

const std::string kAuc = Metric::auc().name();


std::string quoted(const std::string& s) { return csv_text_cell(s); }

// Splits one CSV line, honouring double quotes.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool in_quotes = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') in_quotes = false;
      else cur += c;
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// One CSV row's cells, read strictly: the whole cell must be the number, within range.
struct Cells {
  const std::string& file;
  int line;
  const std::vector<std::string>& cells;

  ConfigError bad(size_t k, const std::string& name, const std::string& what) const {
    return ConfigError(file, line, 1, "column '" + name + "': " + what + ", got '" + cells[k] + "'");
  }
  int integer(size_t k, const std::string& name, int lo) const {
    const std::string& t = cells[k];
    int v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      throw bad(k, name, "expected an integer");
    if (v < lo) throw bad(k, name, "expected at least " + std::to_string(lo));
    return v;
  }
  double number(size_t k, const std::string& name, double lo, double hi) const {
    const std::string& t = cells[k];
    const std::optional<double> parsed = parse_number_text(t);
    if (!parsed || !std::isfinite(*parsed)) throw bad(k, name, "expected a number");
    const double v = *parsed;
    if (v < lo || v > hi) throw bad(k, name, "expected a value in [" + format_fixed(lo, 0) + ", " + format_fixed(hi, 0) + "]");
    return v;
  }
  bool flag(size_t k, const std::string& name) const {
    if (cells[k] != "0" && cells[k] != "1") throw bad(k, name, "expected 0 or 1");
    return cells[k] == "1";
  }
};

// Calls `row` with every non-empty data line of a curio CSV: the file must open, its first
// line must be `header`, and every row must have `columns` cells ("not a curio <kind> CSV").
void for_each_csv_row(const std::string& path, const std::string& header, size_t columns,
                      const char* kind, const std::function<void(const Cells&)>& row) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::string line;
  std::getline(in, line);
  if (line != header)
    throw ConfigError(path, 1, 1, std::string("not a curio ") + kind + " CSV (unexpected header)");
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    if (cells.size() != columns)
      throw ConfigError(path, line_no, 1, "expected " + std::to_string(columns) + " columns, got " +
                                              std::to_string(cells.size()));
    row(Cells{path, line_no, cells});
  }
}

const char* kFoldHeader =
    "fold,image,dataset_index,num_objects,round,played,target,concept,reference,hops,answer_kind,recall,"
    "reward,known_bottom_up,known_top_down,correct_bottom_up,correct_top_down,question,answer";

const Statistic* find(const std::vector<SummaryEntry>& entries, const std::string& policy,
                      const std::string& dataset, const std::string& metric) {
  for (const auto& e : entries)
    if (e.policy == policy && e.dataset == dataset && e.metric == metric) return &e.stat;
  return nullptr;
}

}  // namespace

std::string lead_mark(const std::vector<SummaryEntry>& entries, const std::vector<Comparison>& cmp,
                      const std::vector<std::string>& policies, const std::string& policy,
                      const std::string& dataset, const std::string& metric) {
  if (cmp.empty()) return "";
  const std::string* lead = nullptr;
  const std::string* second = nullptr;
  double a = -1, b = -1;
  for (const auto& p : policies) {
    const Statistic* st = find(entries, p, dataset, metric);
    if (!st || st->n == 0) continue;
    if (st->mean > a) second = lead, b = a, lead = &p, a = st->mean;
    else if (st->mean > b) second = &p, b = st->mean;
  }
  if (!lead || !second || *lead != policy) return "";
  for (const auto& c : cmp)
    if (c.split == dataset && c.metric == metric &&
        ((c.policy == *lead && c.baseline == *second) || (c.policy == *second && c.baseline == *lead)))
      return c.p_value >= 0.05 ? "†" : "";
  return "";
}

namespace {
}  // namespace


std::string fold_csv(const EpisodeLog& log, int fold, const AttributeSchema& schema) {
  std::string s = kFoldHeader;
  s += "\n";
  for (const auto& r : log.rounds) {
    s += std::to_string(fold) + "," + std::to_string(r.image) + "," +
         std::to_string(r.dataset_index) + "," + std::to_string(r.num_objects) + "," +
         std::to_string(r.round) + "," +
         (r.played ? "1" : "0") + ",";
    if (r.played) {
      s += std::to_string(r.choice.target) + "," + schema.concepts[r.choice.concept_index].name +
           "," + std::to_string(r.choice.reference) + "," + (r.choice.one_hop() ? "1" : "0") +
           "," + reply_kind_name(r.kind) + ",";
    } else {
      s += ",,,,,";
    }
    s += format_fixed(r.recall, 6) + "," + format_fixed(r.reward, 6) + "," + std::to_string(r.known_bottom_up) +
         "," + std::to_string(r.known_top_down) + "," + std::to_string(r.correct_bottom_up) + "," +
         std::to_string(r.correct_top_down) + "," + (r.played ? quoted(r.question) : "") + "," +
         (r.played ? quoted(r.answer) : "") + "\n";
  }
  return s;
}

std::string recognition_csv(const EpisodeLog& log, int fold) {
  std::string s = "fold,images_seen,accuracy\n";
  for (const auto& p : log.recognition)
    s += std::to_string(fold) + "," + std::to_string(p.images_seen) + "," + format_fixed(p.accuracy, 6) +
         "\n";
  return s;
}

FoldCurves read_fold_curves(const std::string& fold_csv_path,
                            const std::string& recognition_csv_path) {
  FoldCurves f;
  int last_image = -1;
  for_each_csv_row(fold_csv_path, kFoldHeader, 19, "fold", [&](const Cells& c) {
    const std::vector<std::string>& cells = c.cells;
    FoldRow row;
    row.image = c.integer(1, "image", 0);
    row.num_objects = c.integer(3, "num_objects", 0);
    row.round = c.integer(4, "round", 0);
    row.played = c.flag(5, "played");
    row.one_hop = cells[9] == "1";
    for (int k = 0; k < 3; ++k)
      if (cells[10] == reply_kind_name(static_cast<ReplyKind>(k))) row.kind = k;
    if (row.played && row.kind < 0)
      throw ConfigError(fold_csv_path, c.line, 1, "column 'answer_kind': unknown kind '" +
                                                       cells[10] + "'");
    const double recall = c.number(11, "recall", 0.0, 1.0);
    row.known_bottom_up = c.integer(13, "known_bottom_up", 0);
    row.known_top_down = c.integer(14, "known_top_down", 0);
    row.correct_bottom_up = c.integer(15, "correct_bottom_up", 0);
    row.correct_top_down = c.integer(16, "correct_top_down", 0);
    if (row.image != last_image) {
      f.recall.emplace_back();
      last_image = row.image;
    }
    f.recall.back().push_back(recall);
    f.rows.push_back(row);
  });
  if (!recognition_csv_path.empty()) {
    std::ifstream rin(recognition_csv_path);
    if (rin) {
      std::string line;
      std::getline(rin, line);
      int line_no = 1;
      while (std::getline(rin, line)) {
        ++line_no;
        if (line.empty()) continue;
        const auto cells = split_csv(line);
        if (cells.size() != 3)
          throw ConfigError(recognition_csv_path, line_no, 1, "expected 3 columns");
        const Cells c{recognition_csv_path, line_no, cells};
        f.recognition.push_back({c.integer(1, "images_seen", 0), c.number(2, "accuracy", 0.0, 1.0)});
      }
    }
  }
  return f;
}

FoldCurves read_complete_fold(const std::string& unit_dir, int fold, const FoldShape& shape) {
  namespace fs = std::filesystem;
  const fs::path dir(unit_dir);
  const std::string csv = (dir / fold_file_name(fold)).string();
  const std::string recognition = (dir / recognition_file_name(fold)).string();
  const std::string recover =
      "; delete it and run curio-run --resume to recompute that fold";
  // The recognition file is written before the fold CSV, so a fold CSV without it was not
  // written by a finished unit.
  if (!fs::is_regular_file(recognition))
    throw ConfigError(recognition + ": missing beside " + fold_file_name(fold) +
                      " (the fold is incomplete); delete " + fold_file_name(fold) +
                      " and run curio-run --resume to recompute that fold");
  FoldCurves f = read_fold_curves(csv, recognition);
  const int per_image = shape.rounds + 1;
  const std::string expected = std::to_string(shape.images) + " images x rounds 0.." +
                               std::to_string(shape.rounds) + " (" +
                               std::to_string(static_cast<long long>(shape.images) * per_image) +
                               " rows)";
  auto incomplete = [&](const std::string& what) {
    return ConfigError(csv + ": incomplete: " + what + ", but the protocol asks for " + expected +
                       recover);
  };
  if (static_cast<int>(f.recall.size()) != shape.images)
    throw incomplete("it holds " + std::to_string(f.recall.size()) + " images");
  for (size_t i = 0; i < f.rows.size(); ++i) {
    const FoldRow& r = f.rows[i];
    const int image = static_cast<int>(i) / per_image, round = static_cast<int>(i) % per_image;
    if (r.image != image || r.round != round)
      throw incomplete("row " + std::to_string(i + 2) + " is image " + std::to_string(r.image) +
                       " round " + std::to_string(r.round) + " where image " +
                       std::to_string(image) + " round " + std::to_string(round) + " belongs");
  }
  if (f.rows.size() != static_cast<size_t>(shape.images) * per_image)
    throw incomplete("it holds " + std::to_string(f.rows.size()) + " rows");
  if (!f.recognition.empty() && f.recognition.back().images_seen != shape.images)
    throw ConfigError(recognition + ": incomplete: its last row is after " +
                      std::to_string(f.recognition.back().images_seen) + " images, not the fold's " +
                      std::to_string(shape.images) + recover);
  return f;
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
    const Statistic* st =
        find(entries, p, dataset, Metric::parse(metric).value_or(Metric{}).of_bound(blind).name());
    if (st && st->n > 0 && (!best || st->mean > best->mean)) best = st;
    if (blind && best) break;
  }
  return best;
}

namespace {
const char* kBoundHeader = "fold,image,dataset_index,entries,right_at_start,reachable,blind_reachable";
}  // namespace

std::string bound_csv(const EpisodeLog& log, int fold) {
  std::string s = std::string(kBoundHeader) + "\n";
  for (size_t i = 0; i < log.bounds.size(); ++i) {
    const ImageBound& b = log.bounds[i];
    s += std::to_string(fold) + "," + std::to_string(i) + "," +
         std::to_string(i < log.images.size() ? log.images[i].dataset_index : -1) + "," +
         std::to_string(b.entries) + "," + std::to_string(b.right_at_start) + "," +
         std::to_string(b.reachable) + "," + std::to_string(b.blind_reachable) + "\n";
  }
  return s;
}

std::vector<ImageBound> read_bound_csv(const std::string& path) {
  std::vector<ImageBound> out;
  for_each_csv_row(path, kBoundHeader, 7, "bound", [&](const Cells& c) {
    ImageBound b;
    b.entries = c.integer(3, "entries", 1);
    b.right_at_start = c.integer(4, "right_at_start", 0);
    b.reachable = c.integer(5, "reachable", 0);
    b.blind_reachable = c.integer(6, "blind_reachable", 0);
    if (b.right_at_start + b.reachable > b.entries || b.blind_reachable > b.entries)
      throw ConfigError(path, c.line, 1, "more entries right or reachable than the image has");
    out.push_back(b);
  });
  return out;
}

FoldCurves bound_curves(const std::vector<ImageBound>& bounds, int rounds, bool blind) {
  FoldCurves f;
  for (const ImageBound& b : bounds) {
    QuestionBound q;
    q.entries = b.entries;
    q.right_at_start = blind ? 0 : b.right_at_start;
    q.reachable = blind ? b.blind_reachable : b.reachable;
    std::vector<double> curve;
    // Rounded as a fold CSV rounds recall (6 decimals), so a policy that reaches the bound
    // has a share of exactly 1.
    for (int t = 0; t <= rounds; ++t) curve.push_back(std::round(q.recall_after(t) * 1e6) / 1e6);
    f.recall.push_back(std::move(curve));
  }
  return f;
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
  auto add = [&](const std::string& metric, const std::vector<int>& ids, const std::vector<double>& values) {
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
void check_summary_entry(const SummaryEntry& e, bool has_values, const std::string& path, size_t index) {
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

std::string table_markdown(const std::vector<SummaryEntry>& entries,
                           const std::vector<std::string>& policies,
                           const std::vector<std::string>& datasets,
                           const std::vector<int>& recall_at,
                           const std::vector<Comparison>& comparisons) {
  std::string head = "| Model |", rule = "| --- |";
  for (const auto& d : datasets) {
    for (int k : recall_at)
      head += " " + markdown_cell(d) + " " + Metric::recall_at(k).name() + " |", rule += " ---: |";
    head += " " + markdown_cell(d) + " AUC |", rule += " ---: |";
  }
  std::string s = head + "\n" + rule + "\n";
  for (const auto& p : policies) {
    s += "| " + markdown_cell(p) + " |";
    for (const auto& d : datasets) {
      for (int k : recall_at) {
        const std::string m = Metric::recall_at(k).name();
        const Statistic* st = find(entries, p, d, m);
        s += st ? " " + format_fixed(100 * st->mean, 1) + " ± " + format_fixed(100 * st->ci95, 1) +
                      lead_mark(entries, comparisons, policies, p, d, m) + " |"
                : " – |";
      }
      const Statistic* st = find(entries, p, d, kAuc);
      s += st ? " " + format_fixed(st->mean, 2) + lead_mark(entries, comparisons, policies, p, d, kAuc) + " |"
              : " – |";
    }
    s += "\n";
  }
  const bool bounded = has_bound(entries);
  if (bounded)
    for (const bool blind : {false, true}) {
      s += std::string("| ") + (blind ? "Question bound (blind)" : "Question bound") + " |";
      for (const auto& d : datasets) {
        for (int k : recall_at) {
          const Statistic* st = question_bound_cell(entries, policies, d, Metric::recall_at(k).name(), blind);
          s += st ? " " + format_fixed(100 * st->mean, 1) + " ± " + format_fixed(100 * st->ci95, 1) + " |" : " – |";
        }
        const Statistic* st = question_bound_cell(entries, policies, d, kAuc, blind);
        s += st ? " " + format_fixed(st->mean, 2) + " |" : " – |";
      }
      s += "\n";
    }
  int n = 0;
  for (const auto& e : entries) n = std::max(n, e.stat.n);
  s += "\nRecall in percent (mean ± 95% CI over " + std::to_string(n) +
       " folds); AUC of recall over rounds 0..T, normalised to [0, 1].\n";
  if (bounded)
    s += "Question bound: the highest recall any sequence of questions can reach with curio's "
         "composer and Oracle, from the round-0 memories of the row whose bound is highest; "
         "blind: from uniform memories, the bound without a visual system (docs/semantics.md, "
         "The question bound; summary.json also gives each row's own bound and its share of it).\n";
  if (!comparisons.empty())
    s += "† the best of its column, but its lead over the runner-up is not significant "
         "(paired Wilcoxon signed-rank test over folds, p >= 0.05; summary.json: comparisons).\n";
  return s;
}

std::string table_latex(const std::vector<SummaryEntry>& entries,
                        const std::vector<std::string>& policies,
                        const std::vector<std::string>& datasets,
                        const std::vector<int>& recall_at,
                        const std::vector<Comparison>& comparisons) {
  const size_t per = recall_at.size() + 1;
  std::string s = "\\begin{tabular}{l" + std::string(per * datasets.size(), 'c') + "}\n\\toprule\n";
  for (const auto& d : datasets)
    s += " & \\multicolumn{" + std::to_string(per) + "}{c}{\\textit{" + latex_text(d) + "}}";
  s += " \\\\\nModel";
  for (size_t i = 0; i < datasets.size(); ++i) {
    for (int k : recall_at) s += " & " + Metric::recall_at(k).name();
    s += " & AUC";
  }
  s += " \\\\\n\\midrule\n";
  for (const auto& p : policies) {
    s += "\\textbf{" + latex_text(p) + "}";
    for (const auto& d : datasets) {
      for (int k : recall_at) {
        const std::string m = Metric::recall_at(k).name();
        const Statistic* st = find(entries, p, d, m);
        s += st ? " & " + format_fixed(100 * st->mean, 1) +
                      (lead_mark(entries, comparisons, policies, p, d, m).empty() ? "" : "$^\\dagger$")
                : " & --";
      }
      const Statistic* st = find(entries, p, d, kAuc);
      s += st ? " & " + format_fixed(st->mean, 2) +
                    (lead_mark(entries, comparisons, policies, p, d, kAuc).empty() ? "" : "$^\\dagger$")
              : " & --";
    }
    s += " \\\\\n";
  }
  if (has_bound(entries)) {
    s += "\\midrule\n";
    for (const bool blind : {false, true}) {
      s += blind ? "\\textit{Question bound (blind)}" : "\\textit{Question bound}";
      for (const auto& d : datasets) {
        for (int k : recall_at) {
          const Statistic* st = question_bound_cell(entries, policies, d, Metric::recall_at(k).name(), blind);
          s += st ? " & " + format_fixed(100 * st->mean, 1) : " & --";
        }
        const Statistic* st = question_bound_cell(entries, policies, d, kAuc, blind);
        s += st ? " & " + format_fixed(st->mean, 2) : " & --";
      }
      s += " \\\\\n";
    }
  }
  s += "\\bottomrule\n\\end{tabular}\n";
  if (!comparisons.empty())
    s += "% $^\\dagger$: best of its column, lead over the runner-up not significant "
         "(paired Wilcoxon signed-rank over folds, p >= 0.05)\n";
  return s;
}

std::vector<DialogRound> read_dialog(const std::string& fold_csv_path) {
  std::vector<DialogRound> out;
  for_each_csv_row(fold_csv_path, kFoldHeader, 19, "fold", [&](const Cells& c) {
    const std::vector<std::string>& cells = c.cells;
    DialogRound r;
    r.image = c.integer(1, "image", 0);
    r.dataset_index = c.integer(2, "dataset_index", 0);
    r.round = c.integer(4, "round", 0);
    if (!cells[6].empty()) r.target = c.integer(6, "target", 0);
    if (!cells[8].empty()) r.reference = c.integer(8, "reference", -1);
    r.concept = cells[7];
    r.kind = cells[10];
    r.recall = c.number(11, "recall", 0.0, 1.0);
    r.question = csv_text_value(cells[17]);
    r.answer = csv_text_value(cells[18]);
    out.push_back(std::move(r));
  });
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
            out.first_failure = policy + " on " + dataset + (replicates[r].empty() ? "" : " " + replicates[r]) +
                                " fold " + std::to_string(f) + ": " + why;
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
