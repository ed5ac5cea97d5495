// SPDX-License-Identifier: MIT
// Sweeps (curio/engine/sweep/sweep.hpp).
#include <curio/engine/sweep/sweep.hpp>

#include <cstdio>
#include <filesystem>
#include <map>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/metric.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/training/trainer.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>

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

// One value's metric for one (policy, dataset), as its summary.json has it; n == 0: no
// such row in that run.
struct SweepCell {
  double mean = 0.0, ci95 = 0.0;
  int n = 0;
};

// The metric per (policy, dataset) for every value, rows in first-seen order.
struct SweepCells {
  std::vector<std::pair<std::string, std::string>> rows;  // (policy, dataset)
  std::map<std::pair<std::string, std::string>, std::vector<SweepCell>> cells;
};

SweepCells read_sweep_cells(const fs::path& dir, const std::vector<std::string>& names,
                            const std::string& metric) {
  SweepCells t;
  for (size_t i = 0; i < names.size(); ++i) {
    const fs::path summary = dir / names[i] / "summary.json";
    const nlohmann::json j = nlohmann::json::parse(read_file(summary.string()));
    for (const auto& r : j.at("results")) {
      if (r.at("metric") != metric) continue;
      const std::pair<std::string, std::string> id{r.at("policy"), r.at("split")};
      auto& v = t.cells[id];
      if (v.empty()) t.rows.push_back(id), v.resize(names.size());
      v[i] = {r.at("mean").get<double>(), r.at("ci95").get<double>(), r.at("n").get<int>()};
    }
  }
  return t;
}

// The value with the highest mean among those that have one (the first when none has).
size_t best_value(const std::vector<SweepCell>& v) {
  size_t best = 0;
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i].n > 0 && (v[best].n == 0 || v[i].mean > v[best].mean)) best = i;
  return best;
}

// sweep.md's title, explanation and column heads.
std::string sweep_markdown_head(const std::string& experiment, const SweepSpec& sweep) {
  std::string md = "# Sweep " + experiment + ": " + sweep.key + "\n\n" + sweep.metric +
                   " in percent, mean ± 95% interval over folds; best value in bold. Each "
                   "column is the results directory named under it.\n\n| policy | dataset |";
  for (const auto& v : sweep.values) md += " " + v + " |";
  md += " best |\n| --- | --- |";
  for (size_t i = 0; i < sweep.values.size(); ++i) md += " ---: |";
  return md + " --- |\n";
}

// One cell of sweep.md: "mean ± ci" (AUC as a fraction, R@K in percent), bold when best.
std::string sweep_markdown_cell(const std::string& metric, const SweepCell& c, bool best) {
  const bool auc = Metric::parse(metric).value_or(Metric{}).is_auc();
  const double scale = auc ? 1.0 : 100.0;
  const int digits = auc ? 3 : 1;
  const std::string b =
      format_fixed(scale * c.mean, digits) + " ± " + format_fixed(scale * c.ci95, digits);
  return c.n == 0 ? " — |" : (best ? " **" + b + "** |" : " " + b + " |");
}

// sweep.json and sweep.md: the metric per (policy, dataset) for every value, from each
// run's summary.json, and the best value of each row.
void write_sweep_table(const fs::path& dir, const std::string& experiment, const SweepSpec& sweep,
                       const std::vector<std::string>& names) {
  SweepCells t = read_sweep_cells(dir, names, sweep.metric);
  nlohmann::ordered_json out;
  out["experiment"] = experiment;
  out["key"] = sweep.key;
  out["values"] = sweep.values;
  out["metric"] = sweep.metric;
  out["runs"] = names;
  out["rows"] = nlohmann::ordered_json::array();
  std::string md = sweep_markdown_head(experiment, sweep);
  for (const auto& id : t.rows) {
    const std::vector<SweepCell>& v = t.cells[id];
    const size_t best = best_value(v);
    nlohmann::ordered_json row;
    row["policy"] = id.first;
    row["dataset"] = id.second;
    row["mean"] = nlohmann::ordered_json::array();
    row["ci95"] = nlohmann::ordered_json::array();
    md += "| " + id.first + " | " + id.second + " |";
    for (size_t i = 0; i < v.size(); ++i) {
      row["mean"].push_back(v[i].mean);
      row["ci95"].push_back(v[i].ci95);
      md += sweep_markdown_cell(sweep.metric, v[i], i == best);
    }
    row["best"] = sweep.values[best];
    md += " " + sweep.values[best] + " |\n";
    out["rows"].push_back(row);
  }
  write_file_atomic((dir / "sweep.json").string(), out.dump(2) + "\n");
  write_file_atomic((dir / "sweep.md").string(), md);
  spdlog::info("sweep table in {}", (dir / "sweep.md").string());
}

}  // namespace

int run_sweep(const std::string& file, const std::vector<std::string>& overrides,
              const RunOptions& options) {
  const Experiment base = load_experiment(file, overrides);
  if (!base.sweep.present) throw ConfigError(file + ": no 'sweep:' section");
  if (options.shard_count > 1)
    throw ConfigError(file +
                      ": --shard splits one run, and a sweep is several; run each value "
                      "with --set " +
                      base.sweep.key + "=<value> --shard I/N instead");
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
    if (root)
      spdlog::info("sweep {}: {} = {} ({} of {})", base.name, sweep.key, sweep.values[i], i + 1,
                   sweep.values.size());
    failed += run_experiment(run, options);
  }
  // Only rank 0 writes the table, so that the ranks of an MPI run do not race on its files.
  if (root) write_sweep_table(dir, base.name, sweep, names);
  return failed;
}

TrainSummary train_sweep(const std::string& file, const std::vector<std::string>& overrides,
                         const TrainOptions& options) {
  const Experiment base = load_experiment(file, overrides);
  if (!base.sweep.present) throw ConfigError(file + ": no 'sweep:' section");
  const SweepSpec& sweep = base.sweep;
  const std::string metric = Metric::recall_at(base.protocol.rounds).name();
  if (sweep.metric != metric)
    throw ConfigError(file + ": a training sweep compares the validation " + metric +
                      " that picks the checkpoint; set sweep.metric to " + metric);
  if (base.policy_training.validation_dataset.empty())
    throw ConfigError(file + ": a training sweep needs " + base.section_key("policy_training") +
                      ".validation_dataset");
  const fs::path dir = fs::absolute(fs::path(base.output_dir) / base.name);
  const std::vector<std::string> names = run_names(file, sweep);
  const bool root = !options.group || options.group->rank() == 0;
  std::vector<TrainSummary> results;
  for (size_t i = 0; i < sweep.values.size(); ++i) {
    std::vector<std::string> sets = overrides;
    sets.push_back(sweep.key + "=" + sweep.values[i]);
    sets.push_back("output_dir=" + dir.string());
    sets.push_back("experiment=" + names[i]);
    // --set follows the file's spelling of the section, old or new.
    sets.push_back("policy_training.checkpoint=" + (dir / (names[i] + ".ckpt")).string());
    const Experiment run = load_experiment(file, sets);
    if (root)
      spdlog::info("training sweep {}: {} = {} ({} of {})", base.name, sweep.key, sweep.values[i],
                   i + 1, sweep.values.size());
    // --resume continues the value that was running; the ones after it start afresh.
    TrainOptions run_options = options;
    run_options.resume =
        options.resume && fs::exists(fs::path(training_directory(run)) / "train_state.bin");
    results.push_back(train_policy(run, run_options));
    if (results.back().episodes_done < run.policy_training.episodes)
      return results.back();  // stopped early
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
                     metric + " (on " + base.policy_training.validation_dataset +
                     ") of each run's best "
                     "checkpoint, in percent; the best value in bold.\n\n| " +
                     sweep.key + " | validation " + metric +
                     " | at episode | checkpoint |\n| --- | ---: | ---: | --- |\n";
    for (size_t i = 0; i < results.size(); ++i) {
      out["best_validation"].push_back(results[i].best_validation);
      out["best_episode"].push_back(results[i].best_episode);
      const std::string b = format_fixed(100.0 * results[i].best_validation, 1);
      md += "| " + sweep.values[i] + " | " +
            (i == best ? "**" + std::string(b) + "**" : std::string(b)) + " | " +
            std::to_string(results[i].best_episode) + " | " + names[i] + ".ckpt |\n";
    }
    out["best"] = sweep.values[best];
    write_file_atomic((dir / "sweep.json").string(), out.dump(2) + "\n");
    write_file_atomic((dir / "sweep.md").string(), md);
    spdlog::info("training sweep table in {}", (dir / "sweep.md").string());
  }
  return results[best];
}

}  // namespace curio
