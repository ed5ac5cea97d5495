// SPDX-License-Identifier: MIT
// Algorithm 2 (curio/engine/training/trainer.hpp): what may refuse a training, its data and
// plug-ins, the directory it claims, the state it starts from, and the loop of updates.
#include <curio/engine/training/trainer.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>

#include <unistd.h>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/engine/results/run_inputs.hpp>
#include <curio/engine/run/process_group.hpp>
#include <curio/engine/run/protocol.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/util/parallel.hpp>

#include "engine/training/train_state.hpp"
#include "engine/training/training_callbacks.hpp"
#include "engine/training/training_episodes.hpp"

namespace curio {
namespace fs = std::filesystem;
void check_train_state(const std::string& bytes, const std::string& path) {
  decode_train_state(bytes, path);
}

std::string training_directory(const Experiment& e) {
  return (fs::path(e.output_dir) / (e.name + "_training")).string();
}

namespace {

/// What may refuse a training before its first episode, checked by rank 0: the directory
/// (new, or this training's own), the resume state, the checkpoint's folder, the source tree.
struct Preflight {
  SourceState source;
  bool have_state = false;  ///< a train_state.bin is on disk
};

Preflight preflight(const Experiment& e, const TrainOptions& options, const fs::path& out,
                    const fs::path& state_path) {
  const TrainingSpec& spec = e.policy_training;
  Preflight pf;
  check_output_directory(out.string(), "training", true, "the training directory");
  pf.have_state = fs::exists(state_path);
  if (options.resume && !pf.have_state)
    throw Error("--resume: no training state '" + state_path.string() +
                "' to continue; run without --resume to start");
  if (!options.resume && pf.have_state && !options.force)
    throw Error("'" + state_path.string() +
                "' holds an earlier training; pass --resume to "
                "continue it or --force to start afresh");
  const std::string key = e.section_key("policy_training") + ".checkpoint";
  if (spec.checkpoint.empty()) throw ConfigError(e.file + ": " + key + " is empty");
  const fs::path ck = fs::absolute(spec.checkpoint);
  std::error_code ec;
  fs::create_directories(ck.parent_path(), ec);
  if (fs::is_directory(ck))
    throw Error(key + " '" + spec.checkpoint + "' is a directory, not a file path");
  const fs::path probe = ck.parent_path() / (".curio-probe." + std::to_string(::getpid()));
  std::ofstream test(probe);
  const bool ok = static_cast<bool>(test << "x");
  test.close();
  fs::remove(probe, ec);
  if (!ok)
    throw Error(key + " '" + spec.checkpoint + "': its folder '" + ck.parent_path().string() +
                "' is not writable");
  pf.source = source_state();
  if (pf.source.known && !pf.source.clean && !options.allow_dirty)
    throw Error("the source tree '" + pf.source.tree +
                "' has uncommitted changes (git status); "
                "commit them so that the checkpoint names its code, or pass --allow-dirty "
                "(recorded in the checkpoint's sidecar)");
  if (!pf.source.known)
    train_log()->warn(
        "the source tree's commit is unknown (no git repository at '{}'); the "
        "sidecar records none",
        pf.source.tree);
  return pf;
}

/// The training and validation sets, each checked to be large enough.
void load_training_data(const Experiment& e, bool validate, Dataset& train, Dataset& val) {
  const TrainingSpec& spec = e.policy_training;
  train = materialize_dataset(e.dataset(spec.dataset), false);
  if (train.size() < spec.images_per_episode)
    throw ConfigError(e.file + ": " + e.section_key("policy_training") + ".dataset '" +
                      spec.dataset + "' has " + std::to_string(train.size()) +
                      " images, fewer than " + e.section_key("policy_training") +
                      ".images_per_episode");
  if (!validate) return;
  val = materialize_dataset(e.dataset(spec.validation_dataset), false);
  if (val.size() < static_cast<long long>(spec.validation_folds) * spec.validation_images_per_fold)
    throw ConfigError(e.file + ": validation dataset '" + spec.validation_dataset + "' has " +
                      std::to_string(val.size()) + " images, fewer than folds x images_per_fold");
}

/// One update's episodes (Algorithm 2): run by the policy itself, or, in batches, by the
/// workers of every rank from the state the batch starts with, then applied in order.
std::vector<EpisodeOutcome> run_update(const TrainingRun& run, Policy& policy,
                                       std::vector<PluginPtr<Policy>>& workers, ProcessGroup& group,
                                       bool batched, int ep, int n, int episode_threads) {
  std::vector<EpisodeOutcome> outcomes(static_cast<size_t>(n));
  if (!batched) {
    outcomes[0] = run_training_episode(run, policy, ep, false);
    return outcomes;
  }
  // Each rank runs episodes i = rank, rank + P, ... of the batch, every one from the
  // state the batch starts with; rank 0's order of the updates is the batch's order.
  const std::string& name = run.policy_slot.name();
  const std::string start = policy.save_state();
  std::vector<int> mine;
  for (int i = group.rank(); i < n; i += group.size()) mine.push_back(i);
  std::vector<EpisodeOutcome> local(mine.size());
  collective(group, true, "running a batch of episodes", [&] {
    parallel_for(static_cast<int>(mine.size()), episode_threads, [&](int k, int slot) {
      Policy& w = *workers[static_cast<size_t>(slot)];
      call_plugin(name, "load_state", [&] { w.load_state(start); });
      local[static_cast<size_t>(k)] =
          run_training_episode(run, w, ep + mine[static_cast<size_t>(k)], true);
    });
  });
  std::vector<std::pair<int, EpisodeOutcome>> indexed;
  for (size_t k = 0; k < mine.size(); ++k) indexed.emplace_back(mine[k], std::move(local[k]));
  for (const std::string& part : group.all_gather(encode_outcomes(indexed)))
    decode_outcomes(part, outcomes);
  std::vector<std::string> updates;
  for (auto& o : outcomes) updates.push_back(std::move(o.update));
  call_plugin(name, "apply_updates", [&] { policy.apply_updates(updates); });
  return outcomes;
}

/// The slots a training binds: the policy policy_training.policy names, the visual system,
/// the Oracle.
struct TrainingPlugins {
  size_t slot_index;
  BoundPlugin policy_slot, vision, oracle;
  std::string slot_name() const { return "policies[" + std::to_string(slot_index) + "]"; }
};

TrainingPlugins bind_training_plugins(const Experiment& e) {
  const std::string cache = (fs::path(cache_directory()) / "features").string();
  const PluginRegistry registry(PluginRegistry::default_directories());
  size_t slot = 0;
  for (size_t i = 0; i < e.policies.size(); ++i)
    if (e.policies[i].label == e.policy_training.policy) slot = i;
  return TrainingPlugins{
      slot,
      BoundPlugin(registry, PluginKind::policy, e.policies[slot],
                  "policies[" + std::to_string(slot) + "]", e.base_dir, cache),
      BoundPlugin(registry, PluginKind::visual_system, e.vision, "vision", e.base_dir, cache),
      BoundPlugin(registry, PluginKind::oracle, e.oracle, "oracle", e.base_dir, cache)};
}

/// The checkpoint, its sidecar and the training directory must not be anything the
/// training reads (policy_training.checkpoint naming the experiment file would overwrite it), and a
/// resumed training must read what the interrupted one read. Then rank 0 locks the
/// directory (into `lock`, held for the training) and records the inputs.
void claim_training_directory(const Experiment& e, const TrainOptions& options, ProcessGroup& group,
                              const TrainingPlugins& plugins,
                              const std::vector<const Dataset*>& read, bool have_state,
                              const fs::path& out, std::optional<DirectoryLock>& lock) {
  const bool root = group.rank() == 0;
  const TrainingSpec& spec = e.policy_training;
  const std::vector<NamedPath> inputs = run_inputs(e,
                                                   {{plugins.slot_name(), &plugins.policy_slot},
                                                    {"vision", &plugins.vision},
                                                    {"oracle", &plugins.oracle}},
                                                   read);
  const std::string checkpoint_key = e.section_key("policy_training") + ".checkpoint";
  refuse_outputs_on_inputs({{checkpoint_key, spec.checkpoint, false},
                            {"its sidecar", checkpoint_sidecar(spec.checkpoint), false},
                            {"the training directory", out.string(), true}},
                           inputs);
  // Only rank 0 reads and writes the record (hashing every image takes a second or two).
  nlohmann::ordered_json input_record;
  const fs::path inputs_path = out / "inputs.json";
  collective(group, root, "checking the training's inputs", [&] {
    input_record = input_identity(inputs, read);
    if (!options.resume || !fs::exists(inputs_path)) return;
    const std::string changed = input_difference(
        nlohmann::json::parse(read_file(inputs_path.string()), nullptr, false), input_record);
    if (!changed.empty())
      throw Error("--resume: the training in '" + out.string() + "' read other inputs (" + changed +
                  "); pass --force to start afresh");
  });
  collective(group, root, "claiming the training directory", [&] {
    lock.emplace(out.string(), "curio-train");
    if (!options.resume && have_state) clear_owned_directory(out.string(), "training");
    mark_output_directory(out.string(), "training");
  });
  collective(group, root, "recording the training's inputs",
             [&] { write_file_atomic(inputs_path.string(), input_record.dump(2) + "\n"); });
}

/// The policy to train, refused unless it can train the way this training asks.
PluginPtr<Policy> trainable_policy(const Experiment& e, const BoundPlugin& slot,
                                   const ProcessGroup& group) {
  const TrainingSpec& spec = e.policy_training;
  auto policy = slot.make_policy(e.seed);
  if (!policy->traits().trainable)
    throw ConfigError(e.file + ": policy '" + spec.policy + "' (" + slot.name() +
                      ") is not trainable");
  // One process and one episode per update is Algorithm 2 as written: the policy runs its
  // episode and updates itself. Otherwise episodes defer their updates to a batch step.
  const int batch = spec.batch_episodes;
  if ((batch > 1 || group.size() > 1) && !policy->traits().batch_trainable)
    throw ConfigError(e.file + ": policy '" + spec.policy + "' (" + slot.name() +
                      ") cannot train in batches (PolicyTraits::batch_trainable); set " +
                      e.section_key("policy_training") +
                      ".batch_episodes to 1 and run one process");
  if (group.size() > batch && group.rank() == 0)
    train_log()->warn("{} processes but {}.batch_episodes is {}: {} of them will idle",
                      group.size(), e.section_key("policy_training"), batch, group.size() - batch);
  return policy;
}

/// The state the training starts from: a fresh one, or with --resume rank 0's
/// train_state.bin on every rank, its policy loaded into `policy`.
TrainState starting_state(const Experiment& e, const TrainOptions& options, ProcessGroup& group,
                          const fs::path& state_path, bool have_state, const BoundPlugin& slot,
                          Policy& policy) {
  const bool root = group.rank() == 0;
  // What changes the computation only: a corrected output path still resumes.
  const std::string config_hash = computation_hash(e);
  TrainState st;
  st.config_hash = config_hash;
  std::string state_bytes;
  collective(group, root, "reading the training state", [&] {
    if (!options.resume) return;
    state_bytes = read_file(state_path.string());
    const TrainState on_disk = decode_train_state(state_bytes, state_path.string());
    if (on_disk.config_hash != config_hash)
      throw ConfigError(state_path.string() +
                        ": written for another configuration; remove it or drop --resume");
  });
  if (options.resume) {
    state_bytes = group.all_gather(root ? state_bytes : std::string())[0];
    st = decode_train_state(state_bytes, state_path.string());
    call_plugin(slot.name(), "load_state", [&] { policy.load_state(st.policy_state); });
    if (root)
      train_log()->info("resuming after episode {} of {}", st.episodes_done,
                        e.policy_training.episodes);
  } else if (have_state && root) {
    train_log()->info("starting afresh (--force: replacing {})", state_path.string());
  }
  return st;
}

/// Algorithm 2's loop: updates of policy_training.batch_episodes episodes until
/// policy_training.episodes (or --stop-after), each followed on rank 0 by the callbacks'
/// on_update_done. Returns the episodes done.
int train_updates(const Experiment& e, const TrainingRun& run, Policy& policy, ProcessGroup& group,
                  const TrainOptions& options, int threads, const fs::path& out, TrainState& st,
                  const TrainingCallbacks& callbacks) {
  const TrainingSpec& spec = run.spec;
  const int batch = spec.batch_episodes;
  const bool batched = batch > 1 || group.size() > 1;
  // Per-thread policy instances for the episodes of a batch (rank-local).
  std::vector<PluginPtr<Policy>> workers;
  const int local_episodes = (batch + group.size() - 1) / group.size();
  // The validation thread comes on top: it runs only now and then.
  const int episode_threads = std::max(1, std::min(threads, local_episodes));
  if (batched)
    for (int t = 0; t < episode_threads; ++t)
      workers.push_back(run.policy_slot.make_policy(run.seed));

  int ep = static_cast<int>(st.episodes_done);
  callbacks.emit(&TrainingCallback::on_training_start, TrainingStart{e, out, ep, spec.episodes});
  for (int run_this_call = 0; ep < spec.episodes;) {
    if (options.stop_after >= 0 && run_this_call >= options.stop_after) break;
    const int n = std::min(batch, spec.episodes - ep);
    std::vector<TrainingEpisode> played;
    for (EpisodeOutcome& o :
         run_update(run, policy, workers, group, batched, ep, n, episode_threads))
      played.push_back(
          {ep + static_cast<int>(played.size()) + 1, o.reward, o.recall, std::move(o.stats)});
    ep += n;
    run_this_call += n;
    if (group.rank() != 0) continue;
    st.episodes_done = static_cast<uint32_t>(ep);
    st.policy_state = policy.save_state();
    callbacks.emit(&TrainingCallback::on_update_done,
                   UpdateDone{played, st.policy_state, ep, spec.episodes});
  }
  return ep;
}

}  // namespace

TrainSummary train_policy(const Experiment& e, const TrainOptions& options) {
  if (!e.policy_training.present)
    throw ConfigError(e.file +
                      ": no 'policy_training:' section; curio-train needs one (see "
                      "experiments/KEYS.md)");
  SingleProcess single;
  ProcessGroup& group = options.group ? *options.group : single;
  const bool root = group.rank() == 0;
  const fs::path out = training_directory(e);
  const fs::path state_path = out / "train_state.bin";
  // Rank 0 owns the files; the others learn its verdict.
  Preflight pf;
  collective(group, root, "checking the training directory",
             [&] { pf = preflight(e, options, out, state_path); });
  const TrainingPlugins plugins = bind_training_plugins(e);

  // Rank 0 renders and caches the data sets first; the others then read the cache.
  Dataset train, val;
  const bool validate = !e.policy_training.validation_dataset.empty();
  collective(group, root, "preparing the datasets",
             [&] { load_training_data(e, validate, train, val); });
  collective(group, !root, "preparing the datasets",
             [&] { load_training_data(e, validate, train, val); });
  std::vector<const Dataset*> read{&train};
  if (validate) read.push_back(&val);
  std::optional<DirectoryLock> lock;
  claim_training_directory(e, options, group, plugins, read, pf.have_state, out, lock);

  auto policy = trainable_policy(e, plugins.policy_slot, group);
  const int threads = thread_count(options.threads >= 0 ? options.threads : e.threads);
  TrainState st =
      starting_state(e, options, group, state_path, pf.have_state, plugins.policy_slot, *policy);

  RolloutOptions ro = rollout_options(e);
  ro.recognition_every = 0;  // recognition is an evaluation measure, not needed to train
  const TrainingRun run{
      e.seed, e.policy_training, plugins.policy_slot, plugins.vision, plugins.oracle, train, val,
      ro};
  // Rank 0 writes every file: the others have no callbacks.
  TrainingCallbacks callbacks;
  if (root)
    install_callbacks(callbacks, e, run, st, options, pf.source, threads, group.size(), out);
  const int ep = train_updates(e, run, *policy, group, options, threads, out, st, callbacks);
  callbacks.emit(&TrainingCallback::on_training_end,
                 TrainingEnd{static_cast<int>(st.episodes_done), e.policy_training.episodes,
                             ep == e.policy_training.episodes});
  group.barrier();
  return TrainSummary{static_cast<int>(st.episodes_done), st.best_validation, st.best_episode};
}

}  // namespace curio
