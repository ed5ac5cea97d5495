// SPDX-License-Identifier: MIT
// Algorithm 2 (curio/engine/training/trainer.hpp).
#include <curio/engine/training/trainer.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/engine/results/plot.hpp>
#include <curio/engine/results/run_inputs.hpp>
#include <curio/engine/rollout/metrics.hpp>
#include <curio/engine/run/process_group.hpp>
#include <curio/engine/run/protocol.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/io/number_text.hpp>
#include <curio/util/parallel.hpp>
#include <curio/version.hpp>
#include <curio/io/bounded_read.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

constexpr char kStateMagic[8] = {'C', 'U', 'R', 'I', 'O', 'T', 'R', 'N'};
// Version 2 appends a SHA-256 of every byte before it: a flipped bit anywhere is refused.
// Version 3 adds the validation still running when the state was written.
constexpr uint32_t kStateVersion = 3;
constexpr size_t kChecksumBytes = 64;  // hex digits

// The resumable state: everything the remaining episodes depend on.
struct TrainState {
  std::string config_hash;
  uint32_t episodes_done = 0;
  double best_validation = -1.0;
  int32_t best_episode = -1;
  std::string policy_state;
  std::string best_policy_state;
  std::string curves;  ///< training_curves.csv so far
  /// A validation still running (in the background) when this state was written: the
  /// episode it belongs to (-1: none) and the policy state it validates. A resumed run
  /// runs it again; its result is the same.
  int32_t pending_episode = -1;
  std::string pending_state;
};

void put_u32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void put_f64(std::string& s, double v) { s.append(reinterpret_cast<const char*>(&v), 8); }
void put_bytes(std::string& s, const std::string& b) {
  const uint64_t n = b.size();
  s.append(reinterpret_cast<const char*>(&n), 8);
  s += b;
}

std::string encode(const TrainState& st) {
  std::string s(kStateMagic, 8);
  put_u32(s, kStateVersion);
  put_bytes(s, st.config_hash);
  put_u32(s, st.episodes_done);
  s.append(reinterpret_cast<const char*>(&st.best_validation), 8);
  s.append(reinterpret_cast<const char*>(&st.best_episode), 4);
  put_bytes(s, st.policy_state);
  put_bytes(s, st.best_policy_state);
  put_bytes(s, st.curves);
  s.append(reinterpret_cast<const char*>(&st.pending_episode), 4);
  put_bytes(s, st.pending_state);
  return s + sha256_hex(s);
}

// Reads the fields put_u32/put_bytes/put_f64 wrote, each bounds-checked (without at + n,
// which a corrupt 64-bit length would wrap past the end); `truncated` is the error.
class ByteCursor {
 public:
  ByteCursor(const std::string& s, std::string truncated) : s_(s), truncated_(std::move(truncated)) {}
  void take(void* out, size_t n) {
    need(n);
    std::memcpy(out, s_.data() + at_, n);
    at_ += n;
  }
  void skip(size_t n) {
    need(n);
    at_ += n;
  }
  uint32_t u32() {
    uint32_t v;
    take(&v, 4);
    return v;
  }
  double f64() {
    double v;
    take(&v, 8);
    return v;
  }
  std::string bytes() {
    uint64_t n;
    take(&n, 8);
    need(n);
    std::string b = s_.substr(at_, n);
    at_ += n;
    return b;
  }
  bool done() const { return at_ == s_.size(); }

 private:
  void need(uint64_t n) const {
    if (n > s_.size() - at_) throw Error(truncated_);
  }
  const std::string& s_;
  std::string truncated_;
  size_t at_ = 0;
};

TrainState decode(const std::string& file, const std::string& path) {
  if (file.size() < 12 + kChecksumBytes || std::memcmp(file.data(), kStateMagic, 8) != 0)
    throw Error(path + ": not a curio training state");
  if (uint32_t v; std::memcpy(&v, file.data() + 8, 4), v != kStateVersion)
    throw Error(path + ": training state version " + std::to_string(v) + ", this curio reads " +
                std::to_string(kStateVersion) + "; start afresh without --resume");
  const std::string s = file.substr(0, file.size() - kChecksumBytes);
  if (sha256_hex(s) != file.substr(file.size() - kChecksumBytes))
    throw Error(path + ": checksum mismatch: the training state is corrupted or truncated");
  ByteCursor in(s, path + ": truncated training state");
  in.skip(8);
  if (const uint32_t v = in.u32(); v != kStateVersion)
    throw Error(path + ": training state version " + std::to_string(v) + ", this curio reads " +
                std::to_string(kStateVersion));
  TrainState st;
  st.config_hash = in.bytes();
  st.episodes_done = in.u32();
  in.take(&st.best_validation, 8);
  in.take(&st.best_episode, 4);
  st.policy_state = in.bytes();
  st.best_policy_state = in.bytes();
  st.curves = in.bytes();
  in.take(&st.pending_episode, 4);
  st.pending_state = in.bytes();
  if (!in.done()) throw Error(path + ": trailing bytes after the training state");
  return st;
}

std::string yaml_text(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  return out.c_str();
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
    if (first) header = cells, first = false;
    else rows.push_back(cells);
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
  const Chart recall = chart_of("Training of the policy: recall", {"recall", "val_recall", "val_auc"},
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

// What one training episode gives the host: its figures, and with a deferred update the
// policy's bytes for apply_updates().
struct EpisodeOutcome {
  double reward = 0.0;  ///< return per image
  double recall = 0.0;  ///< final recall of the episode's images
  std::vector<std::pair<std::string, double>> stats;
  std::string update;
};

// Outcomes cross MPI ranks as bytes: (index, reward, recall, stats, update) records.
std::string encode_outcomes(const std::vector<std::pair<int, EpisodeOutcome>>& outcomes) {
  std::string s;
  put_u32(s, static_cast<uint32_t>(outcomes.size()));
  for (const auto& [index, o] : outcomes) {
    put_u32(s, static_cast<uint32_t>(index));
    put_f64(s, o.reward);
    put_f64(s, o.recall);
    put_u32(s, static_cast<uint32_t>(o.stats.size()));
    for (const auto& [name, v] : o.stats) put_bytes(s, name), put_f64(s, v);
    put_bytes(s, o.update);
  }
  return s;
}

void decode_outcomes(const std::string& s, std::vector<EpisodeOutcome>& into) {
  ByteCursor in(s, "training: a truncated batch message from another rank");
  for (uint32_t k = in.u32(); k > 0; --k) {
    const uint32_t index = in.u32();
    if (index >= into.size()) throw Error("training: a batch message names episode " +
                                          std::to_string(index) + " outside the batch");
    EpisodeOutcome& o = into[index];
    o.reward = in.f64();
    o.recall = in.f64();
    for (uint32_t n = in.u32(); n > 0; --n) {
      std::string name = in.bytes();
      o.stats.emplace_back(std::move(name), in.f64());
    }
    o.update = in.bytes();
  }
}

// What every episode and every validation reads; shared by the worker threads, never
// written while they run.
struct TrainingRun {
  const Experiment& e;
  const BoundPlugin& policy_slot;
  const BoundPlugin& vision;
  const BoundPlugin& oracle;
  const Dataset& train;
  const Dataset& val;
  RolloutOptions rollout;
};

// Episode `ep` of Algorithm 2: its images and its fresh visual system come from streams
// derived from the seed and ep alone, so it is the same episode on any thread or rank.
EpisodeOutcome run_training_episode(const TrainingRun& run, Policy& policy, int ep, bool defer) {
  const TrainingSpec& spec = run.e.train;
  const Rng ep_rng = training_episode_stream(run.e.seed, ep);
  const std::vector<int> images =
      sample_images(run.train.size(), spec.images_per_episode, ep_rng.derive(1));
  auto vis = run.vision.make_vision(ep_rng.derive(2).next_u64(), *run.train.schema);
  auto ora = run.oracle.make_oracle(0);
  call_plugin(run.vision.name(), "prepare", [&] { vis->prepare(run.train.view); });
  RolloutOptions ro = run.rollout;
  ro.training_policy = true;
  ro.defer_update = defer;
  const Agent agent{&policy, vis.get(), run.policy_slot.name(), run.vision.name()};
  const Environment env{&run.train, ora.get(), run.oracle.name()};
  const EpisodeLog episode = run_episode(env, images, agent, ro, ep_rng.derive(3).next_u64());
  EpisodeOutcome out;
  for (const auto& r : episode.rounds) out.reward += r.reward;
  out.reward /= spec.images_per_episode;
  out.recall = recall_at(curves_of(episode), episode.budget);
  out.stats = policy.training_stats();
  if (defer) out.update = call_plugin(run.policy_slot.name(), "take_update", [&] { return policy.take_update(); });
  return out;
}

// The greedy policy of `policy_state` on the validation folds: mean R@T and mean AUC.
std::pair<double, double> validate_policy(const TrainingRun& run, const std::string& policy_state) {
  const TrainingSpec& spec = run.e.train;
  auto policy = run.policy_slot.make_policy(run.e.seed);
  call_plugin(run.policy_slot.name(), "load_state", [&] { policy->load_state(policy_state); });
  auto ora = run.oracle.make_oracle(0);
  std::vector<double> r_t, auc;
  for (int f = 0; f < spec.validation_folds; ++f) {
    const std::vector<int> fold_images =
        curio::fold_images(spec.validation_folds, spec.validation_images_per_fold, f).fold;
    const uint64_t fold_seed = validation_fold_seed(run.e.seed, f);
    auto v = run.vision.make_vision(fold_seed, *run.val.schema);
    call_plugin(run.vision.name(), "prepare", [&] { v->prepare(run.val.view); });
    const Agent va{policy.get(), v.get(), run.policy_slot.name(), run.vision.name()};
    const Environment env{&run.val, ora.get(), run.oracle.name()};
    const FoldCurves c = curves_of(run_episode(env, fold_images, va, run.rollout, fold_seed));
    r_t.push_back(recall_at(c, c.rounds()));
    auc.push_back(recall_auc(c));
  }
  return {statistic(r_t).mean, statistic(auc).mean};
}

// Puts a validation's cells into the row of its episode (written with them empty).
void fill_validation_cells(std::string& csv, int episode, const std::string& cells) {
  const std::string key = std::to_string(episode) + ",";
  size_t line = csv.find('\n') + 1;  // past the header
  while (line < csv.size() && csv.compare(line, key.size(), key) != 0)
    line = csv.find('\n', line) + 1;
  const size_t end = csv.find('\n', line);
  if (line >= csv.size() || end == std::string::npos || end < line + 2 ||
      csv.compare(end - 2, 2, ",,") != 0)
    throw Error("training: no row of episode " + std::to_string(episode) + " awaits its validation");
  csv.replace(end - 2, 2, cells);
}

// The columns of training_curves.csv after episode, reward and recall.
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

}  // namespace

void check_train_state(const std::string& bytes, const std::string& path) { decode(bytes, path); }

std::string training_directory(const Experiment& e) {
  return (fs::path(e.output_dir) / (e.name + "_training")).string();
}

namespace {

std::shared_ptr<spdlog::logger> train_log() {
  return spdlog::get("curio.engine") ? spdlog::get("curio.engine") : spdlog::default_logger();
}

/// What may refuse a training before its first episode, checked by rank 0: the directory
/// (new, or this training's own), the resume state, the checkpoint's folder, the source tree.
struct Preflight {
  SourceState source;
  bool have_state = false;  ///< a train_state.bin is on disk
};

Preflight preflight(const Experiment& e, const TrainOptions& options, const fs::path& out,
                    const fs::path& state_path) {
  const TrainingSpec& spec = e.train;
  Preflight pf;
  check_output_directory(out.string(), "training", true, "the training directory");
  pf.have_state = fs::exists(state_path);
  if (options.resume && !pf.have_state)
    throw Error("--resume: no training state '" + state_path.string() +
                "' to continue; run without --resume to start");
  if (!options.resume && pf.have_state && !options.force)
    throw Error("'" + state_path.string() + "' holds an earlier training; pass --resume to "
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
    throw Error(key + " '" + spec.checkpoint + "': its folder '" +
                ck.parent_path().string() + "' is not writable");
  pf.source = source_state();
  if (pf.source.known && !pf.source.clean && !options.allow_dirty)
    throw Error("the source tree '" + pf.source.tree + "' has uncommitted changes (git status); "
                "commit them so that the checkpoint names its code, or pass --allow-dirty "
                "(recorded in the checkpoint's sidecar)");
  if (!pf.source.known)
    train_log()->warn("the source tree's commit is unknown (no git repository at '{}'); the "
                      "sidecar records none", pf.source.tree);
  return pf;
}

/// The training and validation sets, each checked to be large enough.
void load_training_data(const Experiment& e, bool validate, Dataset& train, Dataset& val) {
  const TrainingSpec& spec = e.train;
  train = materialize_dataset(e.dataset(spec.dataset), false);
  if (train.size() < spec.images_per_episode)
    throw ConfigError(e.file + ": " + e.section_key("policy_training") + ".dataset '" +
                      spec.dataset + "' has " + std::to_string(train.size()) +
                      " images, fewer than " + e.section_key("policy_training") +
                      ".images_per_episode");
  if (!validate) return;
  val = materialize_dataset(e.dataset(spec.validation_dataset), false);
  if (val.size() <
      static_cast<long long>(spec.validation_folds) * spec.validation_images_per_fold)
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
      local[static_cast<size_t>(k)] = run_training_episode(run, w, ep + mine[static_cast<size_t>(k)], true);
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


/// training_curves.csv: one row per episode; the header comes with the first, from the
/// policy's statistics, and the validation cells are filled in later.
void append_curve_rows(std::string& curves, std::vector<std::string>& stat_names,
                       const std::vector<TrainingEpisode>& played) {
  for (const TrainingEpisode& o : played) {
    if (curves.empty()) {
      curves = "episode,reward,recall";
      for (const auto& [name, v] : o.stats) curves += "," + name, stat_names.push_back(name);
      curves += ",val_recall,val_auc\n";
    }
    std::string row = std::to_string(o.episode) + "," + format_fixed(o.reward, 6) + "," + format_fixed(o.recall, 6);
    for (const auto& name : stat_names) {
      double v = 0.0;
      for (const auto& [n2, x] : o.stats)
        if (n2 == name) v = x;
      row += "," + format_fixed(v, 6);
    }
    curves += row + ",,\n";
  }
}

void log_episodes(const std::vector<TrainingEpisode>& played, int episodes_done, int episodes,
                  int run_this_call, std::chrono::steady_clock::time_point t0) {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double eta = el / run_this_call * (episodes - episodes_done);
  for (const TrainingEpisode& o : played) {
    std::string extra;
    for (const auto& [name, v] : o.stats) extra += fmt::format(", {} {:.3f}", name, v);
    train_log()->info("episode {}/{}: reward {:.3f}, recall {:.3f}{} ({:.1f} s/episode, ETA {:.0f} s)",
                      o.episode, episodes, o.reward, o.recall, extra, el / run_this_call, eta);
  }
}

/// The best policy as the checkpoint, and its sidecar (command, config, code, data, curves).
void write_checkpoint(const Experiment& e, const TrainOptions& options, const TrainState& st,
                      const TrainingRun& run, const SourceState& source, int processes) {
  const TrainingSpec& spec = e.train;
  const bool validate = !spec.validation_dataset.empty();
  write_file_atomic(spec.checkpoint, st.best_policy_state);
  nlohmann::ordered_json side;
  side["curio_version"] = CURIO_VERSION_STRING;
  side["command"] = options.command;
  side["experiment_file"] = e.file;
  side["seed"] = e.seed;
  side["policy"] = run.policy_slot.name();
  side["policy_version"] = run.policy_slot.plugin().version;
  side["episodes"] = spec.episodes;
  side["images_per_episode"] = spec.images_per_episode;
  side["batch_episodes"] = spec.batch_episodes;
  side["processes"] = processes;
  side["best_episode"] = st.best_episode;
  side["best_validation_recall"] = st.best_validation;
  side["validation_dataset"] = spec.validation_dataset;
  side["config"] = yaml_text(e.resolved);
  side["source"] = {{"tree", source.tree},
                    {"commit", source.known ? source.commit : "unknown"},
                    {"clean", source.known && source.clean},
                    {"allow_dirty", options.allow_dirty}};
  side["policy_params"] = plugin_identity(run.policy_slot, spec.policy)["params"];
  side["vision_params"] = plugin_identity(run.vision, e.vision.type)["params"];
  side["datasets"] = {{"train", fs::path(run.train.directory).filename().string()},
                      {"validation", validate ? fs::path(run.val.directory).filename().string() : ""}};
  side["training_curves"] = st.curves;
  write_file_atomic(checkpoint_sidecar(spec.checkpoint), side.dump(2) + "\n");
}

/// Calls every callback of a training, in order.
class TrainingCallbacks {
 public:
  void add(std::shared_ptr<TrainingCallback> callback) {
    if (callback) list_.push_back(std::move(callback));
  }
  template <class Event>
  void emit(void (TrainingCallback::*hook)(const Event&), const Event& event) const {
    for (const auto& c : list_) ((*c).*hook)(event);
  }

 private:
  std::vector<std::shared_ptr<TrainingCallback>> list_;
};

/// training_curves.csv: a row per episode, with its validation cells once they come, written
/// beside every saved state; its plots beside the checkpoint.
class TrainingCurves final : public TrainingCallback {
 public:
  TrainingCurves(TrainState& st, fs::path dir) : st_(st), dir_(std::move(dir)) {}
  void on_training_start(const TrainingStart&) override {
    if (!st_.curves.empty()) stat_names_ = stat_columns(st_.curves);
  }
  void on_update_done(const UpdateDone& u) override {
    append_curve_rows(st_.curves, stat_names_, u.played);
  }
  void on_validation(const ValidationDone& v) override {
    fill_validation_cells(st_.curves, v.episode, "," + format_fixed(v.recall, 6) + "," + format_fixed(v.auc, 6));
  }
  void on_state_saved(const StateSaved&) override {
    write_file_atomic((dir_ / "training_curves.csv").string(), st_.curves);
  }
  void on_checkpoint(const CheckpointWritten&) override { plot_curves(dir_, st_.curves); }

 private:
  TrainState& st_;
  fs::path dir_;
  std::vector<std::string> stat_names_;
};

/// Judges the best policy. Validation reads a snapshot of the policy, so with a spare
/// thread it runs beside the next episodes; only one is in flight, so the best is picked in
/// episode order. Without a validation set the last policy is the best. A validation in
/// flight stays in the state (pending_*), for a resumed training to run again.
class Validation final : public TrainingCallback {
 public:
  Validation(const TrainingRun& run, TrainState& st, const TrainingCallbacks& all, bool background)
      : run_(run), st_(st), all_(all), background_(background) {}

  void on_training_start(const TrainingStart&) override {
    // A resumed state may hold the validation that was running when it was written.
    if (st_.pending_episode >= 0) launch(st_.pending_episode, st_.pending_state);
  }
  void on_update_done(const UpdateDone& u) override {
    const TrainingSpec& spec = run_.e.train;
    const bool last = u.episodes_done == u.episodes;
    if (spec.validation_dataset.empty()) {
      if (!last) return;
      st_.best_episode = u.episodes_done;
      st_.best_policy_state = u.policy_state;
      return;
    }
    if (u.episodes_done % spec.validate_every != 0 && !last) return;
    finish();
    launch(u.episodes_done, u.policy_state);
    if (!background_) finish();
  }
  /// After the last episode its validation decides the checkpoint. A training stopped
  /// early (--stop-after, as if killed) leaves it in the state, for --resume to run again.
  void on_training_end(const TrainingEnd& end) override {
    if (end.finished) finish();
  }

 private:
  void launch(int episode, std::string snapshot) {
    st_.pending_episode = episode;
    st_.pending_state = snapshot;
    pending_.episode = episode;
    pending_.state = std::move(snapshot);
    const std::string* state = &pending_.state;
    const TrainingRun* run = &run_;
    pending_.result = std::async(background_ ? std::launch::async : std::launch::deferred,
                                 [run, state] { return validate_policy(*run, *state); });
  }
  /// Waits for the validation in flight, if any, and tells every callback its result.
  void finish() {
    if (pending_.episode < 0) return;
    const auto [recall, auc] = pending_.result.get();
    const bool best = recall > st_.best_validation;
    if (best) {
      st_.best_validation = recall;
      st_.best_episode = pending_.episode;
      st_.best_policy_state = std::move(pending_.state);
    }
    st_.pending_episode = -1;
    st_.pending_state.clear();
    const std::string& validated = best ? st_.best_policy_state : pending_.state;
    all_.emit(&TrainingCallback::on_validation,
              ValidationDone{validated, pending_.episode, recall, auc, best});
    pending_ = Pending{};
  }

  struct Pending {
    int episode = -1;
    std::string state;
    std::future<std::pair<double, double>> result;
  };
  const TrainingRun& run_;
  TrainState& st_;
  const TrainingCallbacks& all_;
  bool background_;
  Pending pending_;
};

/// train_state.bin after every update, and again when the last validation comes after it:
/// everything the remaining episodes depend on, so a killed training resumes exactly.
class ResumeState final : public TrainingCallback {
 public:
  ResumeState(const TrainState& st, fs::path path, const TrainingCallbacks& all)
      : st_(st), path_(std::move(path)), all_(all) {}
  void on_update_done(const UpdateDone&) override { save(); }
  void on_validation(const ValidationDone&) override { unsaved_ = true; }
  void on_training_end(const TrainingEnd&) override {
    if (unsaved_) save();
  }

 private:
  void save() {
    write_file_atomic(path_.string(), encode(st_));
    unsaved_ = false;
    all_.emit(&TrainingCallback::on_state_saved,
              StateSaved{path_, static_cast<int>(st_.episodes_done)});
  }
  const TrainState& st_;
  fs::path path_;
  const TrainingCallbacks& all_;
  bool unsaved_ = false;
};

/// The best policy as policy_training.checkpoint with its sidecar, once every episode is done.
class BestCheckpoint final : public TrainingCallback {
 public:
  BestCheckpoint(const TrainOptions& options, const TrainState& st, const TrainingRun& run,
                 SourceState source, int processes, const TrainingCallbacks& all)
      : options_(options), st_(st), run_(run), source_(std::move(source)), processes_(processes),
        all_(all) {}
  void on_training_end(const TrainingEnd& end) override {
    if (!end.finished || st_.best_policy_state.empty()) return;
    write_checkpoint(run_.e, options_, st_, run_, source_, processes_);
    all_.emit(&TrainingCallback::on_checkpoint,
              CheckpointWritten{run_.e.train.checkpoint, st_.best_episode, st_.best_validation});
  }

 private:
  const TrainOptions& options_;
  const TrainState& st_;
  const TrainingRun& run_;
  SourceState source_;
  int processes_;
  const TrainingCallbacks& all_;
};

/// The log lines: each episode and validation (with `progress`), and the checkpoint.
class TrainingLog final : public TrainingCallback {
 public:
  TrainingLog(bool progress, int rounds) : progress_(progress), rounds_(rounds) {}
  void on_training_start(const TrainingStart&) override { t0_ = std::chrono::steady_clock::now(); }
  void on_update_done(const UpdateDone& u) override {
    run_this_call_ += static_cast<int>(u.played.size());
    if (progress_) log_episodes(u.played, u.episodes_done, u.episodes, run_this_call_, t0_);
  }
  void on_validation(const ValidationDone& v) override {
    if (progress_)
      train_log()->info("validation after episode {}: R@{} {:.3f}{}", v.episode, rounds_, v.recall,
                        v.best ? " (best so far)" : "");
  }
  void on_checkpoint(const CheckpointWritten& c) override {
    train_log()->info("best checkpoint (episode {}, validation R@{} {:.3f}) written to {}",
                      c.episode, rounds_, c.validation_recall, c.path);
  }

 private:
  bool progress_;
  int rounds_;
  int run_this_call_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

/// The built-in callbacks in their fixed order, then the caller's.
void install_callbacks(TrainingCallbacks& all, const TrainingRun& run, TrainState& st,
                       const TrainOptions& options, const Preflight& pf, int threads,
                       int processes, const fs::path& out) {
  all.add(std::make_shared<TrainingCurves>(st, out));
  all.add(std::make_shared<Validation>(run, st, all, threads >= 2));
  all.add(std::make_shared<ResumeState>(st, out / "train_state.bin", all));
  all.add(std::make_shared<BestCheckpoint>(options, st, run, pf.source, processes, all));
  all.add(std::make_shared<TrainingLog>(options.progress, run.rollout.rounds));
  for (const auto& extra : options.extra_callbacks) all.add(extra);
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
    if (e.policies[i].label == e.train.policy) slot = i;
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
                              const TrainingPlugins& plugins, const std::vector<const Dataset*>& read,
                              bool have_state, const fs::path& out,
                              std::optional<DirectoryLock>& lock) {
  const bool root = group.rank() == 0;
  const TrainingSpec& spec = e.train;
  const std::vector<NamedPath> inputs =
      run_inputs(e, {{plugins.slot_name(), &plugins.policy_slot}, {"vision", &plugins.vision},
                     {"oracle", &plugins.oracle}}, read);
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
    const std::string changed =
        input_difference(nlohmann::json::parse(read_file(inputs_path.string()), nullptr, false),
                         input_record);
    if (!changed.empty())
      throw Error("--resume: the training in '" + out.string() + "' read other inputs (" +
                  changed + "); pass --force to start afresh");
  });
  collective(group, root, "claiming the training directory", [&] {
    lock.emplace(out.string(), "curio-train");
    if (!options.resume && have_state) clear_owned_directory(out.string(), "training");
    mark_output_directory(out.string(), "training");
  });
  collective(group, root, "recording the training's inputs", [&] {
    write_file_atomic(inputs_path.string(), input_record.dump(2) + "\n");
  });
}

/// The policy to train, refused unless it can train the way this training asks.
PluginPtr<Policy> trainable_policy(const Experiment& e, const BoundPlugin& slot,
                                   const ProcessGroup& group) {
  const TrainingSpec& spec = e.train;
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
                      e.section_key("policy_training") + ".batch_episodes to 1 and run one process");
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
    const TrainState on_disk = decode(state_bytes, state_path.string());
    if (on_disk.config_hash != config_hash)
      throw ConfigError(state_path.string() +
                        ": written for another configuration; remove it or drop --resume");
  });
  if (options.resume) {
    state_bytes = group.all_gather(root ? state_bytes : std::string())[0];
    st = decode(state_bytes, state_path.string());
    call_plugin(slot.name(), "load_state", [&] { policy.load_state(st.policy_state); });
    if (root) train_log()->info("resuming after episode {} of {}", st.episodes_done, e.train.episodes);
  } else if (have_state && root) {
    train_log()->info("starting afresh (--force: replacing {})", state_path.string());
  }
  return st;
}

/// Algorithm 2's loop: updates of policy_training.batch_episodes episodes until
/// policy_training.episodes (or --stop-after), each followed on rank 0 by the callbacks'
/// on_update_done. Returns the episodes done.
int train_updates(const TrainingRun& run, Policy& policy, ProcessGroup& group,
                  const TrainOptions& options, int threads, const fs::path& out, TrainState& st,
                  const TrainingCallbacks& callbacks) {
  const TrainingSpec& spec = run.e.train;
  const int batch = spec.batch_episodes;
  const bool batched = batch > 1 || group.size() > 1;
  // Per-thread policy instances for the episodes of a batch (rank-local).
  std::vector<PluginPtr<Policy>> workers;
  const int local_episodes = (batch + group.size() - 1) / group.size();
  // The validation thread comes on top: it runs only now and then.
  const int episode_threads = std::max(1, std::min(threads, local_episodes));
  if (batched)
    for (int t = 0; t < episode_threads; ++t) workers.push_back(run.policy_slot.make_policy(run.e.seed));

  int ep = static_cast<int>(st.episodes_done);
  callbacks.emit(&TrainingCallback::on_training_start, TrainingStart{run.e, out, ep, spec.episodes});
  for (int run_this_call = 0; ep < spec.episodes;) {
    if (options.stop_after >= 0 && run_this_call >= options.stop_after) break;
    const int n = std::min(batch, spec.episodes - ep);
    std::vector<TrainingEpisode> played;
    for (EpisodeOutcome& o : run_update(run, policy, workers, group, batched, ep, n, episode_threads))
      played.push_back({ep + static_cast<int>(played.size()) + 1, o.reward, o.recall, std::move(o.stats)});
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
  if (!e.train.present)
    throw ConfigError(e.file + ": no 'policy_training:' section; curio-train needs one (see "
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
  const bool validate = !e.train.validation_dataset.empty();
  collective(group, root, "preparing the datasets", [&] { load_training_data(e, validate, train, val); });
  collective(group, !root, "preparing the datasets", [&] { load_training_data(e, validate, train, val); });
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
  const TrainingRun run{e, plugins.policy_slot, plugins.vision, plugins.oracle, train, val, ro};
  // Rank 0 writes every file: the others have no callbacks.
  TrainingCallbacks callbacks;
  if (root) install_callbacks(callbacks, run, st, options, pf, threads, group.size(), out);
  const int ep = train_updates(run, *policy, group, options, threads, out, st, callbacks);
  callbacks.emit(&TrainingCallback::on_training_end,
                 TrainingEnd{static_cast<int>(st.episodes_done), e.train.episodes, ep == e.train.episodes});
  group.barrier();
  return TrainSummary{static_cast<int>(st.episodes_done), st.best_validation, st.best_episode};
}

}  // namespace curio
