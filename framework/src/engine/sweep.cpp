// SPDX-License-Identifier: MIT
// Sweeps (curio/engine/sweep.hpp).
#include <curio/engine/sweep.hpp>

#include <cstdio>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/experiment.hpp>
#include <curio/engine/file_util.hpp>
#include <curio/engine/trainer.hpp>

namespace curio {
namespace fs = std::filesystem;

std::string sweep_run_name(const std::string& key, const std::string& value) {
  const std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  std::string name = last + "_" + value;
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return name;
}

namespace {

// The run names of a sweep's values, refusing two that would share a directory.
std::vector<std::string> run_names(const std::string& file, const SweepSpec& sweep) {
  std::vector<std::string> names;
  for (const std::string& v : sweep.values) {
    names.push_back(sweep_run_name(sweep.key, v));
    for (size_t j = 0; j + 1 < names.size(); ++j)
      if (names[j] == names.back())
        throw ConfigError(file + ": sweep values '" + sweep.values[j] + "' and '" + v +
                          "' would share the directory '" + names.back() + "'");
  }
  return names;
}

}  // namespace

int run_sweep(const std::string& file, const std::vector<std::string>& overrides,
              const RunOptions& options) {
  const Experiment base = load_experiment(file, overrides);
  if (!base.sweep.present) throw ConfigError(file + ": no 'sweep:' section");
  if (options.shard_count > 1)
    throw ConfigError(file + ": --shard splits one run, and a sweep is several; run each value "
                      "with --set " + base.sweep.key + "=<value> --shard I/N instead");
  const SweepSpec& sweep = base.sweep;
  const fs::path dir = fs::path(base.output_dir) / base.name;
  const std::vector<std::string> names = run_names(file, sweep);
  const bool root = !options.group || options.group->rank() == 0;
  int failed = 0;
  for (size_t i = 0; i < sweep.values.size(); ++i) {
    std::vector<std::string> sets = overrides;
    sets.push_back(sweep.key + "=" + sweep.values[i]);
    sets.push_back("output_dir=" + dir.string());
    sets.push_back("experiment=" + names[i]);
    const Experiment run = load_experiment(file, sets);
    if (root) spdlog::info("sweep {}: {} = {} ({} of {})", base.name, sweep.key, sweep.values[i], i + 1,
                           sweep.values.size());
    failed += run_experiment(run, options);
  }
  if (!root) return failed;

  // The table: metric per (policy, dataset) for every value, from each run's summary.json.
  struct Cell {
    double mean = 0.0, ci95 = 0.0;
    int n = 0;
  };
  std::vector<std::pair<std::string, std::string>> rows;  // (policy, dataset), first-seen order
  std::map<std::pair<std::string, std::string>, std::vector<Cell>> cells;
  for (size_t i = 0; i < names.size(); ++i) {
    const fs::path summary = dir / names[i] / "summary.json";
    const nlohmann::json j = nlohmann::json::parse(read_file(summary.string()));
    for (const auto& r : j.at("results")) {
      if (r.at("metric") != sweep.metric) continue;
      const std::pair<std::string, std::string> id{r.at("policy"), r.at("split")};
      auto& v = cells[id];
      if (v.empty()) rows.push_back(id), v.resize(names.size());
      v[i] = {r.at("mean").get<double>(), r.at("ci95").get<double>(), r.at("n").get<int>()};
    }
  }
  nlohmann::ordered_json out;
  out["experiment"] = base.name;
  out["key"] = sweep.key;
  out["values"] = sweep.values;
  out["metric"] = sweep.metric;
  out["runs"] = names;
  out["rows"] = nlohmann::ordered_json::array();
  std::string md = "# Sweep " + base.name + ": " + sweep.key + "\n\n" + sweep.metric +
                   " in percent, mean ± 95% interval over folds; best value in bold. Each "
                   "column is the results directory named under it.\n\n| policy | dataset |";
  for (const auto& v : sweep.values) md += " " + v + " |";
  md += " best |\n| --- | --- |";
  for (size_t i = 0; i < sweep.values.size(); ++i) md += " ---: |";
  md += " --- |\n";
  for (const auto& id : rows) {
    const std::vector<Cell>& v = cells[id];
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i)
      if (v[i].n > 0 && (v[best].n == 0 || v[i].mean > v[best].mean)) best = i;
    nlohmann::ordered_json row;
    row["policy"] = id.first;
    row["dataset"] = id.second;
    row["mean"] = nlohmann::ordered_json::array();
    row["ci95"] = nlohmann::ordered_json::array();
    md += "| " + id.first + " | " + id.second + " |";
    for (size_t i = 0; i < v.size(); ++i) {
      row["mean"].push_back(v[i].mean);
      row["ci95"].push_back(v[i].ci95);
      char b[64];
      const double scale = sweep.metric == "AUC" ? 1.0 : 100.0;
      std::snprintf(b, sizeof b, sweep.metric == "AUC" ? "%.3f ± %.3f" : "%.1f ± %.1f",
                    scale * v[i].mean, scale * v[i].ci95);
      md += v[i].n == 0 ? " — |" : (i == best ? " **" + std::string(b) + "** |" : " " + std::string(b) + " |");
    }
    row["best"] = sweep.values[best];
    md += " " + sweep.values[best] + " |\n";
    out["rows"].push_back(row);
  }
  write_file_atomic((dir / "sweep.json").string(), out.dump(2) + "\n");
  write_file_atomic((dir / "sweep.md").string(), md);
  spdlog::info("sweep table in {}", (dir / "sweep.md").string());
  return failed;
}

TrainSummary train_sweep(const std::string& file, const std::vector<std::string>& overrides,
                         const TrainOptions& options) {
  const Experiment base = load_experiment(file, overrides);
  if (!base.sweep.present) throw ConfigError(file + ": no 'sweep:' section");
  const SweepSpec& sweep = base.sweep;
  const std::string metric = "R@" + std::to_string(base.protocol.rounds);
  if (sweep.metric != metric)
    throw ConfigError(file + ": a training sweep compares the validation " + metric +
                      " that picks the checkpoint; set sweep.metric to " + metric);
  if (base.train.validation_dataset.empty())
    throw ConfigError(file + ": a training sweep needs train.validation_dataset");
  const fs::path dir = fs::absolute(fs::path(base.output_dir) / base.name);
  const std::vector<std::string> names = run_names(file, sweep);
  const bool root = !options.group || options.group->rank() == 0;
  std::vector<TrainSummary> results;
  for (size_t i = 0; i < sweep.values.size(); ++i) {
    std::vector<std::string> sets = overrides;
    sets.push_back(sweep.key + "=" + sweep.values[i]);
    sets.push_back("output_dir=" + dir.string());
    sets.push_back("experiment=" + names[i]);
    sets.push_back("train.checkpoint=" + (dir / (names[i] + ".ckpt")).string());
    const Experiment run = load_experiment(file, sets);
    if (root) spdlog::info("training sweep {}: {} = {} ({} of {})", base.name, sweep.key,
                           sweep.values[i], i + 1, sweep.values.size());
    // --resume continues the value that was running; the ones after it start afresh.
    TrainOptions run_options = options;
    run_options.resume =
        options.resume && fs::exists(fs::path(training_directory(run)) / "train_state.bin");
    results.push_back(train_policy(run, run_options));
    if (results.back().episodes_done < run.train.episodes) return results.back();  // stopped early
  }
  size_t best = 0;
  for (size_t i = 1; i < results.size(); ++i)
    if (results[i].best_validation > results[best].best_validation) best = i;
  if (root) {
    nlohmann::ordered_json out;
    out["experiment"] = base.name;
    out["key"] = sweep.key;
    out["values"] = sweep.values;
    out["metric"] = "validation " + metric;
    out["runs"] = names;
    out["best_validation"] = nlohmann::ordered_json::array();
    out["best_episode"] = nlohmann::ordered_json::array();
    std::string md = "# Training sweep " + base.name + ": " + sweep.key + "\n\nThe validation " +
                     metric + " (on " + base.train.validation_dataset + ") of each run's best "
                     "checkpoint, in percent; the best value in bold.\n\n| " + sweep.key +
                     " | validation " + metric + " | at episode | checkpoint |\n| --- | ---: | ---: | --- |\n";
    for (size_t i = 0; i < results.size(); ++i) {
      out["best_validation"].push_back(results[i].best_validation);
      out["best_episode"].push_back(results[i].best_episode);
      char b[32];
      std::snprintf(b, sizeof b, "%.1f", 100.0 * results[i].best_validation);
      md += "| " + sweep.values[i] + " | " + (i == best ? "**" + std::string(b) + "**" : std::string(b)) +
            " | " + std::to_string(results[i].best_episode) + " | " + names[i] + ".ckpt |\n";
    }
    out["best"] = sweep.values[best];
    write_file_atomic((dir / "sweep.json").string(), out.dump(2) + "\n");
    write_file_atomic((dir / "sweep.md").string(), md);
    spdlog::info("training sweep table in {}", (dir / "sweep.md").string());
  }
  return results[best];
}

}  // namespace curio
