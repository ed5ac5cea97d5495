// SPDX-License-Identifier: MIT
// training_curves.csv and its plots (training/training_curves.hpp).
#include "engine/training/training_curves.hpp"

#include <algorithm>
#include <utility>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/plot.hpp>
#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>

namespace curio {
namespace fs = std::filesystem;

void append_curve_rows(std::string& curves, std::vector<std::string>& stat_names,
                       const std::vector<TrainingEpisode>& played) {
  for (const TrainingEpisode& o : played) {
    if (curves.empty()) {
      curves = "episode,reward,recall";
      for (const auto& [name, v] : o.stats) curves += "," + name, stat_names.push_back(name);
      curves += ",val_recall,val_auc\n";
    }
    std::string row = std::to_string(o.episode) + "," + format_fixed(o.reward, 6) + "," +
                      format_fixed(o.recall, 6);
    for (const auto& name : stat_names) {
      double v = 0.0;
      for (const auto& [n2, x] : o.stats)
        if (n2 == name) v = x;
      row += "," + format_fixed(v, 6);
    }
    curves += row + ",,\n";
  }
}

void fill_validation_cells(std::string& csv, int episode, const std::string& cells) {
  const std::string key = std::to_string(episode) + ",";
  size_t line = csv.find('\n') + 1;  // past the header
  while (line < csv.size() && csv.compare(line, key.size(), key) != 0)
    line = csv.find('\n', line) + 1;
  const size_t end = csv.find('\n', line);
  if (line >= csv.size() || end == std::string::npos || end < line + 2 ||
      csv.compare(end - 2, 2, ",,") != 0)
    throw Error("training: no row of episode " + std::to_string(episode) +
                " awaits its validation");
  csv.replace(end - 2, 2, cells);
}

std::vector<std::string> stat_columns(const std::string& csv) {
  std::vector<std::string> names;
  const std::string head = csv.substr(0, csv.find('\n'));
  size_t a = 0;
  for (int col = 0;; ++col) {
    const size_t b = head.find(',', a);
    const std::string name = head.substr(a, b == std::string::npos ? b : b - a);
    if (col >= 3 && name != "val_recall" && name != "val_auc") names.push_back(name);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return names;
}

void plot_curves(const fs::path& dir, const std::string& csv) {
  // Columns: episode, reward, recall, <stats...>, val_recall, val_auc.
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t start = 0;
  bool first = true;
  while (start < csv.size()) {
    const size_t end = csv.find('\n', start);
    const std::string line = csv.substr(start, end == std::string::npos ? end : end - start);
    start = end == std::string::npos ? csv.size() : end + 1;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    size_t a = 0;
    while (true) {
      const size_t b = line.find(',', a);
      cells.push_back(line.substr(a, b == std::string::npos ? b : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    if (first)
      header = cells, first = false;
    else
      rows.push_back(cells);
  }
  // One chart per scale: the recalls (0..1) that say whether training works, then the
  // optimisation statistics, each on its own axis (an advantage can be negative, a gradient
  // norm spikes to 4: on one shared axis they flatten everything else).
  auto column = [&](const std::string& name) {
    Series s;
    s.label = name;
    for (size_t c = 1; c < header.size(); ++c) {
      if (header[c] != name) continue;
      for (const auto& r : rows)
        if (c < r.size() && !r[c].empty()) {
          s.x.push_back(parse_number_text(r[0]).value_or(0.0));
          s.y.push_back(parse_number_text(r[c]).value_or(0.0));
        }
    }
    return s;
  };
  auto chart_of = [&](const std::string& title, const std::vector<std::string>& names,
                      const std::string& note, bool unit_range) {
    Chart chart{title, "episode", "", {}, 0.0, 1.0, note};
    double lo = 0.0, hi = unit_range ? 1.0 : 0.0;
    for (const auto& n : names) {
      Series s = column(n);
      for (double v : s.y) lo = std::min(lo, v), hi = std::max(hi, v);
      if (!s.x.empty()) chart.series.push_back(std::move(s));
    }
    if (!unit_range) {
      const double pad = 0.05 * std::max(hi - lo, 1e-9);
      chart.y_min = lo < 0 ? lo - pad : 0.0;
      chart.y_max = hi + pad;
    }
    return chart;
  };
  const Chart recall =
      chart_of("Training of the policy: recall", {"recall", "val_recall", "val_auc"},
               "recall: final recall of the training images of an episode; "
               "val_*: greedy policy on the validation folds (R@T, AUC)",
               true);
  write_file_atomic((dir / "training_curves.svg").string(), chart_svg(recall));
  write_file_atomic((dir / "training_curves.png").string(), chart_png(recall));
  const std::vector<std::pair<std::string, std::vector<std::string>>> panels = {
      {"reward", {"reward", "mean_return"}},
      {"entropy", {"policy_entropy"}},
      {"value_loss", {"value_loss", "mean_advantage"}},
      {"grad_norm", {"grad_norm", "one_hop_share"}}};
  for (const auto& [stem, names] : panels) {
    const Chart c = chart_of("Training of the policy: " + names.front(), names,
                             "per episode; reward: return per image", false);
    if (c.series.empty()) continue;
    write_file_atomic((dir / ("training_" + stem + ".svg")).string(), chart_svg(c));
    write_file_atomic((dir / ("training_" + stem + ".png")).string(), chart_png(c));
  }
}

}  // namespace curio
