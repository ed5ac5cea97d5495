// SPDX-License-Identifier: MIT
// The evaluation protocol and experiment runner (curio/engine/run/evaluation.hpp).
#include <curio/engine/run/evaluation.hpp>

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

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <curio/engine/config/run_errors.hpp>
#include <curio/engine/data/generate.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/process_state.hpp>
#include <curio/engine/host/unit_guard.hpp>
#include <curio/engine/results/fold_files.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/engine/results/report.hpp>
#include <curio/engine/results/run_inputs.hpp>
#include <curio/engine/results/summary.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/engine/run/pretrain.hpp>
#include <curio/engine/run/process_group.hpp>
#include <curio/engine/run/protocol.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/util/parallel.hpp>
#include <curio/version.hpp>

#include "engine/run/run_reporters.hpp"

namespace curio {
namespace fs = std::filesystem;
namespace {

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
    const int n = fold_size(e.protocol, d.size());
    out.images_per_fold.push_back(n);
    if (n > 0 && n != e.protocol.images_per_fold) {
      engine_log()->warn("dataset '{}' has {} images, fewer than {} folds x {}: {} images per fold",
                         name, d.size(), e.protocol.folds, e.protocol.images_per_fold,
                         out.images_per_fold.back());
    } else if (n == 0) {
      throw ConfigError(e.file + ": dataset '" + name + "' has " + std::to_string(d.size()) +
                        " images, but protocol needs " + std::to_string(e.protocol.folds) +
                        " folds x " + std::to_string(e.protocol.images_per_fold) +
                        " images; lower protocol.folds or protocol.images_per_fold, or set "
                        "protocol.fit_to_data: true");
    }
  }
  return out;
}

using Unit = RunUnit;

/// Every (seed, policy, dataset, fold) of the protocol, in the fixed order shards split.
std::vector<Unit> protocol_units(const std::vector<uint64_t>& seeds,
                                 const std::vector<PluginSlot>& policies, int folds,
                                 const EvaluationData& data, const fs::path& out) {
  std::vector<Unit> units;
  const std::vector<std::string> subdirs = replicate_directories(seeds);
  for (size_t r = 0; r < seeds.size(); ++r)
    for (size_t p = 0; p < policies.size(); ++p)
      for (size_t d = 0; d < data.datasets.size(); ++d)
        for (int f = 0; f < folds; ++f) {
          Unit u;
          u.policy = static_cast<int>(p);
          u.dataset = static_cast<int>(d);
          u.fold = f;
          u.replicate = static_cast<int>(r);
          // The same seed for every policy on a (dataset, fold): paired comparisons start
          // from the same visual-system initialisation.
          u.seed = evaluation_fold_seed(seeds[r], data.datasets[d].name, f);
          u.policy_label = policies[p].label;
          u.dataset_name = data.datasets[d].name;
          u.dir = unit_directory(out, policies[p].label, data.datasets[d].name, subdirs[r]);
          units.push_back(std::move(u));
        }
  return units;
}

/// A message for the .error file and the log: bad_alloc says what it was allocating for.
std::string failure_text(const std::exception& ex, int rounds, int images) {
  if (dynamic_cast<const std::bad_alloc*>(&ex))
    return "out of memory (std::bad_alloc) for a fold of " + std::to_string(images) + " images x " +
           std::to_string(rounds + 1) +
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
      if (options.resume)
        engine_log()->info("{}: nothing to resume, starting afresh", out.string());
      return false;
    case OutputState::foreign:
      check_output_directory(out.string(), "results", options.force, "the " + where);
      return false;  // not reached: foreign directories are always refused
    case OutputState::owned: break;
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
  throw Error(
      "the " + where + " holds the results of an earlier run" +
      (mismatch.empty() ? std::string(" of this configuration") : " of " + mismatch) +
      "; pass --resume to complete it, --force to replace it, or choose another output_dir");
}

std::string shard_text(const RunOptions& o) {
  return std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
}

/// Refuses, before any binding or rendering, a results directory that cannot be used: a
/// foreign one, or one below a file or an unwritable folder.
void check_results_writable(const fs::path& out, const RunOptions& options) {
  if (inspect_output_directory(out.string(), "results") == OutputState::foreign)
    check_output_directory(out.string(), "results", options.force, "the results directory");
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

/// Configures each plug-in once, so that a bad parameter is reported once, not per fold.
void check_plugins_configure(const BoundExperiment& bound, const EvaluationData& data) {
  for (const auto& d : data.datasets) bound.vision->make_vision(0, *d.schema);
  bound.oracle->make_oracle(0);
  for (const auto& p : bound.policies) p.make_policy(0);
}

/// run.json: what the results are computed from (configuration, code, inputs).
nlohmann::ordered_json run_record_of(const Experiment& e, const BoundExperiment& bound,
                                     const RunOptions& options) {
  nlohmann::ordered_json r;
  r["schema_version"] = kResultsSchemaVersion;
  r["experiment"] = e.name;
  r["computation_hash"] = computation_hash(e);
  r["code"] = code_identity(bound.all());
  r["config"] = resolved_config(e);
  if (options.shard_count > 1) r["shard"] = shard_text(options);
  return r;
}

/// Every file the results are computed from, refused as an output place; on rank 0 also
/// hashed into run.json's "inputs" (hashing every image takes a second or two, and only
/// rank 0 claims the directory and writes run.json).
void record_inputs(const Experiment& e, const BoundExperiment& bound, const EvaluationData& data,
                   const std::optional<Dataset>& pretrain_source, const fs::path& out, bool root,
                   nlohmann::ordered_json& run_record) {
  std::vector<std::pair<std::string, const BoundPlugin*>> slots{{"vision", bound.vision.get()},
                                                                {"oracle", bound.oracle.get()}};
  for (size_t p = 0; p < bound.policies.size(); ++p)
    slots.emplace_back("policies[" + std::to_string(p) + "]", &bound.policies[p]);
  std::vector<const Dataset*> read;
  for (const auto& d : data.datasets) read.push_back(&d);
  if (pretrain_source) read.push_back(&*pretrain_source);
  const std::vector<NamedPath> inputs = run_inputs(e, slots, read);
  refuse_outputs_on_inputs({{"results directory", out.string(), true}}, inputs);
  if (root) run_record["inputs"] = input_identity(inputs, read);
}

/// Ours-Partial: one pre-trained visual state per (seed, evaluated dataset) (its schema),
/// loaded at the start of every fold of that dataset; empty states without `pretrain:`.
std::vector<std::vector<std::string>> pretrained_states(const VisionPretraining& pretraining,
                                                        const std::vector<uint64_t>& seeds,
                                                        const BoundExperiment& bound,
                                                        const EvaluationData& data,
                                                        const std::optional<Dataset>& source) {
  std::vector<std::vector<std::string>> pretrained(seeds.size(),
                                                   std::vector<std::string>(data.datasets.size()));
  if (!pretraining.present) return pretrained;
  for (size_t r = 0; r < seeds.size(); ++r)
    for (size_t d = 0; d < data.datasets.size(); ++d) {
      const auto t0 = std::chrono::steady_clock::now();
      const uint64_t seed = pretraining_seed(seeds[r], data.datasets[d].name);
      pretrained[r][d] =
          pretrain_vision(*bound.vision, *source, *data.datasets[d].schema, pretraining, seed);
      engine_log()->info(
          "vision pre-trained on the true labels of '{}' for '{}' ({} steps, {:.1f} s)",
          source->name, data.datasets[d].name, pretraining.steps,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  return pretrained;
}

/// Which units are this shard's (`mine`) and which of those this process runs (`todo`).
struct Assignment {
  std::vector<size_t> mine, todo;
  size_t kept = 0;  ///< units of `mine` already whole on disk (a resume)
};

/// A shard takes every shard_count-th unit of the fixed order, starting at shard_index; a
/// resume keeps the units already whole on disk; the rest are dealt round-robin over the
/// processes of the run.
Assignment assign_units(const std::vector<Unit>& units, const std::vector<FoldShape>& shapes,
                        const RunOptions& options, const ProcessGroup& group, bool keep_units) {
  Assignment a;
  for (size_t i = 0; i < units.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(options.shard_count)) == options.shard_index)
      a.mine.push_back(i);
  std::vector<size_t> pending;
  for (size_t i : a.mine) {
    if (!(keep_units && fs::exists(units[i].csv()))) {
      pending.push_back(i);
      continue;
    }
    // A kept unit must be whole: a cut file would otherwise pass into the summary.
    if (group.rank() == 0)
      read_complete_fold(units[i].dir.string(), units[i].fold,
                         shapes[static_cast<size_t>(units[i].dataset)]);
  }
  for (size_t k = 0; k < pending.size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(group.size())) == group.rank())
      a.todo.push_back(pending[k]);
  a.kept = a.mine.size() - pending.size();
  return a;
}

/// What the worker threads share: the run's fixed inputs.
struct FoldRunner {
  const Experiment& e;
  const BoundExperiment& bound;
  const EvaluationData& data;
  const std::vector<std::vector<std::string>>& pretrained;
  const RolloutOptions& ro;
  const RunReporters& reporters;
  const ProcessState& process;  ///< as the run began, before any plug-in was loaded

  /// Plays one unit and has the reporters write its files; returns its R@T, throws what
  /// failed it.
  double run(const Unit& u) const {
    const Dataset& d = data.datasets[static_cast<size_t>(u.dataset)];
    const int n = data.images_per_fold[static_cast<size_t>(u.dataset)];
    const BoundPlugin& policy = bound.policies[static_cast<size_t>(u.policy)];
    auto pol = policy.make_policy(u.seed);
    auto vis = bound.vision->make_vision(u.seed, *d.schema);
    auto ora = bound.oracle->make_oracle(u.seed);
    call_plugin(bound.vision->name(), "prepare", [&] { vis->prepare(d.view); });
    const FoldImages split = fold_images(e.protocol.folds, n, u.fold);
    const Agent agent{pol.get(), vis.get(), policy.name(), bound.vision->name()};
    const Environment env{&d, ora.get(), bound.oracle->name()};
    RolloutOptions fold_options = ro;
    fold_options.initial_vision_state =
        &pretrained[static_cast<size_t>(u.replicate)][static_cast<size_t>(u.dataset)];
    fold_options.question_bound = true;
    const EpisodeLog log = run_episode(env, split.fold, agent, fold_options, u.seed, split.heldout);
    const std::string changed = process.restore();
    if (!changed.empty())
      engine_log()->warn(
          "{} on {} fold {}: a plug-in changed {}; curio put it back (plug-ins of "
          "this fold: policy '{}', vision '{}', oracle '{}'; other folds running "
          "beside it saw the change)",
          e.policies[static_cast<size_t>(u.policy)].label, d.name, u.fold, changed, policy.name(),
          bound.vision->name(), bound.oracle->name());
    reporters.unit_played(u, log, *d.schema);
    return recall_at(curves_of(log), log.budget);
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The threads that play this process's `units`: RunOptions' or the experiment's count (0:
/// one per core), never more than there are units.
int worker_threads(int experiment_threads, const RunOptions& options, size_t units) {
  return thread_count(options.threads >= 0 ? options.threads : experiment_threads,
                      static_cast<long long>(units));
}

/// "Random on standard fold 3 (policy plug-in 'random', vision 'blind', oracle 'clevr')":
/// what the unit guard names when a plug-in ends the process.
std::string unit_identity(const FoldRunner& runner, const Unit& u) {
  const BoundPlugin& policy = runner.bound.policies[static_cast<size_t>(u.policy)];
  return runner.e.policies[static_cast<size_t>(u.policy)].label + " on " +
         runner.data.datasets[static_cast<size_t>(u.dataset)].name + " fold " +
         std::to_string(u.fold) + " (policy plug-in '" + policy.name() + "', vision '" +
         runner.bound.vision->name() + "', oracle '" + runner.bound.oracle->name() + "')";
}

/// Plays one unit. A failure leaves its message in `failure` and, where it can, an .error
/// file. Returns what the reporters are told of it, less the run's counts.
UnitDone play_unit(const FoldRunner& runner, const Unit& u, std::string& failure) {
  const auto t0 = std::chrono::steady_clock::now();
  const UnitInFlight in_flight(unit_identity(runner, u), u.error().string());
  UnitDone done{u};
  done.rounds = runner.ro.dialog.rounds;
  try {
    done.recall = runner.run(u);
  } catch (const std::exception& ex) {
    failure = failure_text(ex, runner.ro.dialog.rounds,
                           runner.data.images_per_fold[static_cast<size_t>(u.dataset)]);
    done.error = failure;
    // A reporter after the fold files may fail the unit: a failed unit has no fold CSV, so
    // the summary counts it failed and a resume runs it again.
    std::error_code ec;
    fs::remove(u.csv(), ec);
    try {
      write_file_atomic(u.error().string(), failure + "\n");
    } catch (const std::exception& wex) {
      done.error += " (and its .error file could not be written: " + std::string(wex.what()) + ")";
    }
  }
  done.seconds = seconds_since(t0);
  for (const fs::path& file : {u.csv(), u.recognition(), u.bound(), u.error()})
    if (fs::exists(file)) done.files.push_back(file);
  return done;
}

/// Runs `todo` on `threads` threads and tells the reporters of each unit as it ends, one
/// unit at a time. A unit that fails leaves its message in `failures` (indexed like
/// `units`). What a reporter throws is rethrown once every unit has run.
void run_units(const FoldRunner& runner, const std::vector<Unit>& units,
               const std::vector<size_t>& todo, int threads,
               std::chrono::steady_clock::time_point t_start, std::vector<std::string>& failures,
               const std::atomic<bool>* stop) {
  int finished = 0;
  std::mutex report_mutex;
  std::exception_ptr reporter_failure;
  parallel_for(
      static_cast<int>(todo.size()), threads,
      [&](int k, int) {
        UnitDone done = play_unit(runner, units[todo[k]], failures[todo[k]]);
        std::lock_guard<std::mutex> guard(report_mutex);
        done.finished = ++finished;
        done.total = static_cast<int>(todo.size());
        done.elapsed_seconds = seconds_since(t_start);
        try {
          runner.reporters.unit_done(done);
        } catch (...) {
          if (!reporter_failure) reporter_failure = std::current_exception();
        }
      },
      stop);
  if (reporter_failure) std::rethrow_exception(reporter_failure);
}

/// RunOptions::stop was set: the folds that ran are written whole; say how far it got.
void throw_if_stopped(const RunOptions& options, const std::vector<Unit>& units,
                      const std::vector<size_t>& todo) {
  if (!options.stop || !*options.stop) return;
  int written = 0;
  for (size_t k : todo) written += fs::exists(units[k].csv()) ? 1 : 0;
  throw RunInterrupted("interrupted: " + std::to_string(written) + " of " +
                       std::to_string(todo.size()) +
                       " folds to run are written (whole); run "
                       "it again with --resume to continue");
}

/// manifest.json as far as it is known before the units run: the run record plus where,
/// when and with what it runs. The ManifestReporter completes it at the end.
nlohmann::ordered_json manifest_of(const Experiment& e, const BoundExperiment& bound,
                                   const EvaluationData& data,
                                   const nlohmann::ordered_json& run_record,
                                   const RunOptions& options, int processes,
                                   const std::string& started) {
  nlohmann::ordered_json m;
  m["schema_version"] = kResultsSchemaVersion;
  m["experiment"] = e.name;
  m["experiment_file"] = fs::absolute(e.file).lexically_normal().string();
  m["curio_version"] = CURIO_VERSION_STRING;
  m["plugin_abi"] = CURIO_PLUGIN_ABI_VERSION;
  m["seed"] = e.seed;
  if (e.seeds.size() > 1) m["seeds"] = e.seeds;
  m["threads"] = nullptr;  // this key and the two times hold their place until the end
  m["host"] = host_name();
  m["cpu"] = cpu_model();
  m["started_utc"] = started;
  m["finished_utc"] = nullptr;
  m["wall_seconds"] = nullptr;
  m["processes"] = processes;
  if (options.shard_count > 1) m["shard"] = shard_text(options);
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
  return m;
}

/// The reporters of a run, in a fixed order: the built-in ones, then the caller's.
RunReporters reporters_of(const ReportOptions& report, const RunOptions& options,
                          nlohmann::ordered_json manifest) {
  RunReporters reporters;
  reporters.add(std::make_shared<FoldFilesReporter>());
  reporters.add(std::make_shared<RunRecordReporter>());
  reporters.add(std::make_shared<SummaryReporter>());
  reporters.add(std::make_shared<ManifestReporter>(std::move(manifest)));
  reporters.add(std::make_shared<ReportReporter>(report));
  reporters.add(std::make_shared<ProgressReporter>(options.progress));
  for (const auto& extra : options.extra_reporters) reporters.add(extra);
  return reporters;
}

/// The message of a run whose every fold failed: the first failure of this process, in
/// unit order, else the first the directory's .error files hold.
std::string first_failure(const std::vector<Unit>& units, const std::vector<size_t>& todo,
                          const std::vector<std::string>& failures, const std::string& on_disk) {
  for (size_t k : todo)
    if (!failures[k].empty())
      return units[k].policy_label + " on " + units[k].dataset_name + " fold " +
             std::to_string(units[k].fold) + ": " + failures[k];
  return on_disk;
}

/// Rank 0, after every unit ran: the failed folds and (unless a shard) the summary, all
/// from the files on disk, for the reporters' on_run_end. Returns the number of failed folds.
int finish_run(const Experiment& e, const EvaluationData& data, const RunReporters& reporters,
               const RunOptions& options, const std::vector<FoldShape>& shapes,
               const std::vector<Unit>& units, const Assignment& assigned,
               const std::vector<std::string>& failures, RunEnd& end) {
  end.units = static_cast<int>(assigned.mine.size());
  if (options.shard_count > 1) {
    // A shard holds some units only: no summary until curio-report --merge joins them.
    end.shard = shard_text(options);
    for (size_t k : assigned.mine)
      if (!fs::exists(units[k].csv())) ++end.failed;
    reporters.run_end(end);
    return end.failed;
  }
  std::vector<std::string> labels, names;
  for (const auto& p : e.policies) labels.push_back(p.label);
  for (const auto& d : data.datasets) names.push_back(d.name);
  const DirectorySummary summary =
      summarize_directory(end.results_dir.string(), labels, names, shapes, e.protocol.folds,
                          e.protocol.recall_at, replicate_directories(e.seeds));
  if (summary.failed == summary.units && summary.units > 0)
    throw RunFailed("every fold (" + std::to_string(summary.units) +
                    ") failed; no summary written. "
                    "The first: " +
                    first_failure(units, assigned.todo, failures, summary.first_failure));
  end.summary = &summary;
  end.failed = summary.failed;
  reporters.run_end(end);
  return summary.failed;
}

}  // namespace

int run_experiment(const Experiment& e, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  const ProcessState process = ProcessState::capture();
  // Absolute before any plug-in runs: a plug-in's chdir must not move the results.
  const fs::path out = fs::absolute(fs::path(e.output_dir) / e.name).lexically_normal();
  check_results_writable(out, options);
  const std::string feature_cache = (fs::path(cache_directory()) / "features").string();
  SingleProcess single;
  ProcessGroup& group = options.group ? *options.group : single;
  const bool root = group.rank() == 0;
  const BoundExperiment bound = bind_plugins(e, feature_cache);
  // Rank 0 first: it may render a dataset into the cache, which the others then read.
  EvaluationData data;
  collective(group, root, "preparing the datasets", [&] { data = materialize_datasets(e); });
  collective(group, !root, "preparing the datasets", [&] { data = materialize_datasets(e); });
  check_plugins_configure(bound, data);

  nlohmann::ordered_json run_record = run_record_of(e, bound, options);
  std::optional<Dataset> pretrain_source;
  if (e.vision_pretraining.present)
    pretrain_source = materialize_dataset(e.dataset(e.vision_pretraining.dataset), false);
  record_inputs(e, bound, data, pretrain_source, out, root, run_record);
  const auto pretrained =
      pretrained_states(e.vision_pretraining, e.seeds, bound, data, pretrain_source);
  const RunReporters reporters =
      reporters_of(ReportOptions{e.write_tables, e.write_plots}, options,
                   manifest_of(e, bound, data, run_record, options, group.size(), started));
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
    reporters.run_start(RunStart{e, out, run_record});
  });

  const std::vector<Unit> units = protocol_units(e.seeds, e.policies, e.protocol.folds, data, out);
  std::vector<FoldShape> shapes;
  for (int n : data.images_per_fold) shapes.push_back({n, e.protocol.rounds});
  const Assignment assigned = assign_units(units, shapes, options, group, options.resume);
  // Nobody writes a unit before every rank has chosen its units from the directory.
  group.barrier();
  if (options.resume && root)
    engine_log()->info("resuming: {} of {} folds already on disk", assigned.kept,
                       assigned.mine.size());

  const RolloutOptions ro = rollout_options(e);
  const int threads = worker_threads(e.threads, options, assigned.todo.size());
  // Each failure's message as it happened: on a full disk its .error file cannot be written.
  std::vector<std::string> failures(units.size());
  // From here a plug-in that ends the process leaves .error files and no lock behind.
  arm_unit_guard("curio-run", root ? (out / kLockFile).string() : "");
  struct Disarm {
    ~Disarm() { disarm_unit_guard(); }
  } disarm_at_end;
  collective(group, true, "running the units", [&] {
    run_units(FoldRunner{e, bound, data, pretrained, ro, reporters, process}, units, assigned.todo,
              threads, t_start, failures, options.stop);
  });
  throw_if_stopped(options, units, assigned.todo);
  if (!root) {
    int failed = 0;
    for (size_t k : assigned.todo) failed += fs::exists(units[k].csv()) ? 0 : 1;
    return failed;
  }
  RunEnd end{e, out};
  end.started_utc = started;
  end.finished_utc = utc_now();
  end.wall_seconds = seconds_since(t_start);
  end.threads = threads;
  end.processes = group.size();
  return finish_run(e, data, reporters, options, shapes, units, assigned, failures, end);
}

}  // namespace curio
