// SPDX-License-Identifier: MIT
// The evaluation protocol and experiment runner (curio/engine/evaluation.hpp).
#include <curio/engine/evaluation.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/file_util.hpp>
#include <curio/engine/manifest.hpp>
#include <curio/engine/output_dir.hpp>
#include <curio/engine/generate.hpp>
#include <curio/engine/plugin_host.hpp>
#include <curio/engine/process_group.hpp>
#include <curio/engine/protocol.hpp>
#include <curio/engine/pretrain.hpp>
#include <curio/engine/report.hpp>
#include <curio/engine/results.hpp>
#include <curio/engine/rollout.hpp>
#include <curio/engine/run_inputs.hpp>
#include <curio/engine/tool.hpp>
#include <curio/version.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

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

/// Every plug-in slot of an experiment, bound and checked.
struct BoundExperiment {
  std::unique_ptr<BoundPlugin> vision, oracle;
  std::vector<BoundPlugin> policies;
  std::vector<const BoundPlugin*> all() const {
    std::vector<const BoundPlugin*> v{vision.get(), oracle.get()};
    for (const auto& p : policies) v.push_back(&p);
    return v;
  }
};

BoundExperiment bind_plugins(const Experiment& e, const std::string& feature_cache) {
  const PluginRegistry registry(PluginRegistry::default_directories());
  BoundExperiment b;
  b.vision = std::make_unique<BoundPlugin>(registry, PluginKind::visual_system, e.vision, "vision",
                                           e.base_dir, feature_cache);
  b.oracle = std::make_unique<BoundPlugin>(registry, PluginKind::oracle, e.oracle, "oracle",
                                           e.base_dir, feature_cache);
  for (size_t i = 0; i < e.policies.size(); ++i)
    b.policies.emplace_back(registry, PluginKind::policy, e.policies[i],
                            "policies[" + std::to_string(i) + "]", e.base_dir, feature_cache);
  return b;
}

/// The evaluated datasets, loaded or rendered, with the images per fold of each.
struct EvaluationData {
  std::vector<Dataset> datasets;
  std::vector<int> images_per_fold;
};

EvaluationData materialize_datasets(const Experiment& e) {
  EvaluationData out;
  for (const auto& name : e.evaluate) {
    out.datasets.push_back(materialize_dataset(e.dataset(name), false));
    const Dataset& d = out.datasets.back();
    const int needed = e.protocol.folds * e.protocol.images_per_fold;
    out.images_per_fold.push_back(e.protocol.images_per_fold);
    if (d.size() < needed && e.protocol.fit_to_data && d.size() >= e.protocol.folds) {
      out.images_per_fold.back() = d.size() / e.protocol.folds;
      engine_log()->warn("dataset '{}' has {} images, fewer than {} folds x {}: {} images per fold",
                         name, d.size(), e.protocol.folds, e.protocol.images_per_fold,
                         out.images_per_fold.back());
    } else if (d.size() < needed) {
      throw ConfigError(e.file + ": dataset '" + name + "' has " + std::to_string(d.size()) +
                        " images, but protocol needs " + std::to_string(e.protocol.folds) +
                        " folds x " + std::to_string(e.protocol.images_per_fold) +
                        " images; lower protocol.folds or protocol.images_per_fold, or set "
                        "protocol.fit_to_data: true");
    }
  }
  return out;
}

/// One (policy, dataset, fold) of the protocol and where its files go.
struct Unit {
  int policy = 0, dataset = 0, fold = 0;
  int replicate = 0;  ///< index into Experiment::seeds
  uint64_t seed = 0;
  fs::path dir;  ///< <out>/<policy>/<dataset>[/seed_<s>]
  fs::path csv() const { return dir / fold_file_name(fold); }
  fs::path recognition() const { return dir / recognition_file_name(fold); }
  fs::path error() const { return dir / (fold_file_name(fold).substr(0, 7) + ".error"); }
};

std::vector<Unit> protocol_units(const Experiment& e, const EvaluationData& data, const fs::path& out) {
  std::vector<Unit> units;
  const std::vector<std::string> subdirs = replicate_directories(e.seeds);
  for (size_t r = 0; r < e.seeds.size(); ++r)
    for (size_t p = 0; p < e.policies.size(); ++p)
      for (size_t d = 0; d < data.datasets.size(); ++d)
        for (int f = 0; f < e.protocol.folds; ++f) {
          Unit u;
          u.policy = static_cast<int>(p);
          u.dataset = static_cast<int>(d);
          u.fold = f;
          u.replicate = static_cast<int>(r);
          // The same seed for every policy on a (dataset, fold): paired comparisons start
          // from the same visual-system initialisation.
          u.seed = evaluation_fold_seed(e.seeds[r], data.datasets[d].name, f);
          u.dir = out / label_directory(e.policies[p].label) / data.datasets[d].name / subdirs[r];
          units.push_back(std::move(u));
        }
  return units;
}

/// A message for the .error file and the log: bad_alloc says what it was allocating for.
std::string failure_text(const std::exception& ex, const Experiment& e, int images) {
  if (dynamic_cast<const std::bad_alloc*>(&ex))
    return "out of memory (std::bad_alloc) for a fold of " + std::to_string(images) +
           " images x " + std::to_string(e.protocol.rounds + 1) +
           " rounds; lower protocol.rounds or protocol.images_per_fold";
  return ex.what();
}

/// Claims the results directory: locks it, then applies the overwrite rules to what it
/// holds. Returns true when units already on disk may be kept (a matching resume).
bool claim_results_directory(const fs::path& out, const RunOptions& options,
                             const nlohmann::ordered_json& run_record) {
  const std::string where = "results directory '" + out.string() + "'";
  switch (inspect_output_directory(out.string(), "results")) {
    case OutputState::absent:
    case OutputState::empty:
      if (options.resume) engine_log()->info("{}: nothing to resume, starting afresh", out.string());
      return false;
    case OutputState::foreign:
      check_output_directory(out.string(), "results", options.force, "the " + where);
      return false;  // not reached: foreign directories are always refused
    case OutputState::owned:
      break;
  }
  std::string mismatch;
  try {
    const auto before = nlohmann::json::parse(read_file((out / "run.json").string()));
    if (before.value("computation_hash", "") != run_record["computation_hash"].get<std::string>())
      mismatch = "a different configuration";
    else if (before.value("shard", "") != run_record.value("shard", ""))
      mismatch = "another shard (" + before.value("shard", std::string("none")) + ")";
    else if (before.value("code", "") != run_record["code"].get<std::string>())
      mismatch = "different code (curio or plug-in binaries changed)";
    else if (const std::string changed =
                 input_difference(before.value("inputs", nlohmann::json()), run_record["inputs"]);
             !changed.empty())
      mismatch = "other inputs (" + changed + ")";
  } catch (const std::exception&) {
    mismatch = "a run whose run.json is missing or unreadable";
  }
  if (options.resume && mismatch.empty()) return true;
  if (options.force) {
    engine_log()->info("{}: replacing the earlier results{}", out.string(),
                       mismatch.empty() ? "" : " (they came from " + mismatch + ")");
    clear_owned_directory(out.string(), "results");
    return false;
  }
  if (options.resume)
    throw Error("cannot resume the " + where + ": it holds results of " + mismatch +
                "; pass --force to replace them, or choose another output_dir");
  throw Error("the " + where + " holds the results of an earlier run" +
              (mismatch.empty() ? std::string(" of this configuration") : " of " + mismatch) +
              "; pass --resume to complete it, --force to replace it, or choose another output_dir");
}

std::string shard_text(const RunOptions& o) {
  return std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
}

void write_unit(const Unit& u, const EpisodeLog& log, const AttributeSchema& schema) {
  std::error_code ec;
  fs::remove(u.error(), ec);
  // The recognition file first: the fold CSV's presence marks a finished unit.
  write_file_atomic(u.recognition().string(), recognition_csv(log, u.fold));
  if (!log.bounds.empty())
    write_file_atomic((u.dir / bound_file_name(u.fold)).string(), bound_csv(log, u.fold));
  write_file_atomic(u.csv().string(), fold_csv(log, u.fold, schema));
}

}  // namespace

int run_experiment(const Experiment& e, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  const fs::path out = fs::path(e.output_dir) / e.name;
  // Refuse a directory that cannot be used before binding, rendering or running anything.
  if (inspect_output_directory(out.string(), "results") == OutputState::foreign)
    check_output_directory(out.string(), "results", options.force, "the results directory");
  {
    fs::path probe = fs::absolute(out);
    while (!fs::exists(probe) && probe.has_parent_path() && probe != probe.parent_path())
      probe = probe.parent_path();
    if (!fs::is_directory(probe))
      throw Error("cannot write the results directory '" + out.string() + "': '" + probe.string() +
                  "' is not a directory");
    if (::access(probe.c_str(), W_OK) != 0)
      throw Error("cannot write the results directory '" + out.string() + "': '" + probe.string() +
                  "' is not writable");
  }

  const std::string feature_cache = (fs::path(cache_directory()) / "features").string();
  SingleProcess single;
  ProcessGroup& group = options.group ? *options.group : single;
  const bool root = group.rank() == 0;
  const BoundExperiment bound = bind_plugins(e, feature_cache);
  // Rank 0 first: it may render a dataset into the cache, which the others then read.
  EvaluationData data;
  collective(group, root, "preparing the datasets", [&] { data = materialize_datasets(e); });
  collective(group, !root, "preparing the datasets", [&] { data = materialize_datasets(e); });
  // Check once that each plug-in configures, so a bad parameter is not reported per fold.
  for (const auto& d : data.datasets) bound.vision->make_vision(0, *d.schema);
  bound.oracle->make_oracle(0);
  for (const auto& p : bound.policies) p.make_policy(0);

  nlohmann::ordered_json run_record;
  run_record["schema_version"] = kResultsSchemaVersion;
  run_record["experiment"] = e.name;
  run_record["computation_hash"] = computation_hash(e);
  run_record["code"] = code_identity(bound.all());
  run_record["config"] = config_json(e);
  if (options.shard_count > 1) run_record["shard"] = shard_text(options);

  std::optional<Dataset> pretrain_source;
  if (e.pretrain.present) pretrain_source = materialize_dataset(e.dataset(e.pretrain.dataset), false);
  {
    // What the results are computed from, and the guard that they cannot overwrite it.
    std::vector<std::pair<std::string, const BoundPlugin*>> slots{{"vision", bound.vision.get()},
                                                                  {"oracle", bound.oracle.get()}};
    for (size_t p = 0; p < bound.policies.size(); ++p)
      slots.emplace_back("policies[" + std::to_string(p) + "]", &bound.policies[p]);
    std::vector<const Dataset*> read;
    for (const auto& d : data.datasets) read.push_back(&d);
    if (pretrain_source) read.push_back(&*pretrain_source);
    const std::vector<NamedPath> inputs = run_inputs(e, slots, read);
    refuse_outputs_on_inputs({{"results directory", out.string(), true}}, inputs);
    // Hashing every image takes a second or two: only rank 0 claims the directory and
    // writes run.json, so only it needs the record.
    if (root) run_record["inputs"] = input_identity(inputs, read);
  }

  // Ours-Partial: one pre-trained state per (seed, evaluated dataset) (its schema), loaded
  // at the start of every fold of that dataset.
  std::vector<std::vector<std::string>> pretrained(
      e.seeds.size(), std::vector<std::string>(data.datasets.size()));
  if (e.pretrain.present) {
    const Dataset& source = *pretrain_source;
    for (size_t r = 0; r < e.seeds.size(); ++r)
      for (size_t d = 0; d < data.datasets.size(); ++d) {
        const auto t0 = std::chrono::steady_clock::now();
        const uint64_t seed = pretraining_seed(e.seeds[r], data.datasets[d].name);
        pretrained[r][d] =
            pretrain_vision(*bound.vision, source, *data.datasets[d].schema, e.pretrain, seed);
        engine_log()->info("vision pre-trained on the true labels of '{}' for '{}' ({} steps, {:.1f} s)",
                           source.name, data.datasets[d].name, e.pretrain.steps,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
  }

  // Rank 0 owns the directory (lock, overwrite rules, run.json); every rank then learns
  // whether units on disk are kept from the directory itself.
  std::optional<DirectoryLock> lock;
  collective(group, root, "claiming the results directory", [&] {
    lock.emplace(out.string(), "curio-run");
    if (claim_results_directory(out, options, run_record)) {
      // Writers killed mid-write leave "<file>.tmp.<pid>" beside the units they never finished.
      if (const int n = remove_stale_temporaries(out.string()))
        engine_log()->info("resuming: removed {} temporary file(s) of an interrupted run", n);
    }
    mark_output_directory(out.string(), "results");
    write_file_atomic((out / "run.json").string(), run_record.dump(2) + "\n");
  });
  const bool keep_units = options.resume;

  const std::vector<Unit> units = protocol_units(e, data, out);
  // A shard runs every shard_count-th unit of the fixed order, starting at shard_index.
  const bool sharded = options.shard_count > 1;
  std::vector<size_t> mine, todo;
  for (size_t i = 0; i < units.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(options.shard_count)) == options.shard_index)
      mine.push_back(i);
  std::vector<FoldShape> shapes;
  for (int n : data.images_per_fold) shapes.push_back({n, e.protocol.rounds});
  std::vector<size_t> pending;
  for (size_t i : mine) {
    if (!(keep_units && fs::exists(units[i].csv()))) {
      pending.push_back(i);
      continue;
    }
    // A kept unit must be whole: a cut file would otherwise pass into the summary.
    if (root) read_complete_fold(units[i].dir.string(), units[i].fold,
                                 shapes[static_cast<size_t>(units[i].dataset)]);
  }
  // The pending units dealt round-robin over the processes of the run.
  for (size_t k = 0; k < pending.size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(group.size())) == group.rank())
      todo.push_back(pending[k]);
  // Nobody writes a unit before every rank has chosen its units from the directory.
  group.barrier();
  if (keep_units && root)
    engine_log()->info("resuming: {} of {} folds already on disk", mine.size() - pending.size(),
                       mine.size());

  const RolloutOptions ro = rollout_options(e);

  int threads = options.threads >= 0 ? options.threads : e.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(todo.size())));

  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  // Each failure's message as it happened: on a full disk its .error file cannot be written.
  std::vector<std::string> failures(units.size());
  std::mutex progress_mutex;
  auto worker = [&] {
    for (size_t k = next++; k < todo.size(); k = next++) {
      const Unit& u = units[todo[k]];
      const auto t0 = std::chrono::steady_clock::now();
      const Dataset& d = data.datasets[static_cast<size_t>(u.dataset)];
      const int n = data.images_per_fold[static_cast<size_t>(u.dataset)];
      std::string error;
      double recall = 0.0;
      try {
        auto pol = bound.policies[static_cast<size_t>(u.policy)].make_policy(u.seed);
        auto vis = bound.vision->make_vision(u.seed, *d.schema);
        auto ora = bound.oracle->make_oracle(u.seed);
        call_plugin(bound.vision->name(), "prepare", [&] { vis->prepare(d.view); });
        const FoldImages split = fold_images(e.protocol.folds, n, u.fold);
        Agent agent{pol.get(), vis.get(), ora.get(), bound.policies[static_cast<size_t>(u.policy)].name(),
                    bound.vision->name(), bound.oracle->name()};
        RolloutOptions fold_options = ro;
        fold_options.initial_vision_state =
            &pretrained[static_cast<size_t>(u.replicate)][static_cast<size_t>(u.dataset)];
        fold_options.question_bound = true;
        const EpisodeLog log = run_episode(d, split.fold, agent, fold_options, u.seed, split.heldout);
        write_unit(u, log, *d.schema);
        recall = recall_at(curves_of(log, ro.rounds), ro.rounds);
      } catch (const std::exception& ex) {
        error = failure_text(ex, e, n);
        failures[todo[k]] = error;
        try {
          write_file_atomic(u.error().string(), error + "\n");
        } catch (const std::exception& wex) {
          error += " (and its .error file could not be written: " + std::string(wex.what()) + ")";
        }
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int finished = ++done;
      if (options.progress) {
        std::lock_guard<std::mutex> guard(progress_mutex);
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double eta = elapsed / finished * (static_cast<double>(todo.size()) - finished);
        if (error.empty())
          engine_log()->info("[{}/{}] {} on {} fold {}: R@{} {:.1f} ({:.1f} s), ETA {}", finished,
                             todo.size(), e.policies[u.policy].label, d.name, u.fold, ro.rounds,
                             100 * recall, seconds, hms(eta));
        else
          engine_log()->error("[{}/{}] {} on {} fold {} FAILED: {}", finished, todo.size(),
                              e.policies[u.policy].label, d.name, u.fold, error);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  group.barrier();
  if (!root) {
    int failed = 0;
    for (size_t k : todo) failed += fs::exists(units[k].csv()) ? 0 : 1;
    return failed;
  }

  // Results from the files on disk, in a fixed order whatever the thread count or resume.
  std::vector<std::string> labels, names;
  for (const auto& p : e.policies) labels.push_back(p.label);
  for (const auto& d : data.datasets) names.push_back(d.name);
  int shard_failed = 0;
  for (size_t k : mine)
    if (!fs::exists(units[k].csv())) ++shard_failed;
  nlohmann::ordered_json m;
  m["schema_version"] = kResultsSchemaVersion;
  m["experiment"] = e.name;
  m["experiment_file"] = fs::absolute(e.file).lexically_normal().string();
  m["curio_version"] = CURIO_VERSION_STRING;
  m["plugin_abi"] = CURIO_PLUGIN_ABI_VERSION;
  m["seed"] = e.seed;
  if (e.seeds.size() > 1) m["seeds"] = e.seeds;
  m["threads"] = threads;
  m["host"] = host_name();
  m["cpu"] = cpu_model();
  m["started_utc"] = started;
  m["finished_utc"] = utc_now();
  m["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  m["processes"] = group.size();
  if (sharded) m["shard"] = shard_text(options);
  m["computation_hash"] = run_record["computation_hash"];
  m["config"] = run_record["config"];
  if (!e.reference.empty()) m["reference"] = e.reference;
  m["plugins"]["vision"] = plugin_identity(*bound.vision, e.vision.type);
  m["plugins"]["oracle"] = plugin_identity(*bound.oracle, e.oracle.type);
  m["plugins"]["policies"] = nlohmann::ordered_json::array();
  for (size_t p = 0; p < bound.policies.size(); ++p)
    m["plugins"]["policies"].push_back(plugin_identity(bound.policies[p], e.policies[p].label));
  for (size_t i = 0; i < data.datasets.size(); ++i)
    m["datasets"].push_back(dataset_identity(data.datasets[i], data.images_per_fold[i]));
  m["answer_kinds"] = {"answer", "ambiguous_question", "invalid_question"};
  if (sharded) {
    // A shard holds some units only: no summary until curio-report --merge joins them.
    m["failed_folds"] = shard_failed;
    write_file_atomic((out / "manifest.json").string(), m.dump(2) + "\n");
    engine_log()->info("shard {} in {} ({} folds, {} failed); join the shards with "
                       "curio-report --merge", shard_text(options), out.string(), mine.size(),
                       shard_failed);
    return shard_failed;
  }
  const DirectorySummary summary =
      summarize_directory(out.string(), labels, names, shapes, e.protocol.folds, e.protocol.recall_at,
                          replicate_directories(e.seeds));
  if (summary.failed == summary.units && summary.units > 0) {
    std::string first = summary.first_failure;
    for (size_t k : todo)
      if (!failures[k].empty()) {
        first = e.policies[units[k].policy].label + " on " +
                data.datasets[units[k].dataset].name + " fold " + std::to_string(units[k].fold) +
                ": " + failures[k];
        break;
      }
    throw RunFailed("every fold (" + std::to_string(summary.units) + ") failed; no summary written. "
                    "The first: " + first);
  }
  const int failed_total = summary.failed;
  const auto& entries = summary.entries;
  write_file_atomic((out / "summary.json").string(), summary_json(e.name, entries, summary.comparisons));
  m["failed_folds"] = failed_total;
  write_file_atomic((out / "manifest.json").string(), m.dump(2) + "\n");
  write_report(out.string(), ReportOptions{e.write_tables, e.write_plots});
  engine_log()->info("results in {} ({} folds, {} failed, {})", out.string(), units.size(),
                     failed_total, hms(m["wall_seconds"].get<double>()));
  return failed_total;
}

}  // namespace curio
