// SPDX-License-Identifier: MIT
// Algorithm 2 (curio/engine/trainer.hpp).
#include <curio/engine/trainer.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/evaluation.hpp>
#include <curio/engine/file_util.hpp>
#include <curio/engine/manifest.hpp>
#include <curio/engine/output_dir.hpp>
#include <curio/engine/metrics.hpp>
#include <curio/engine/plot.hpp>
#include <curio/engine/plugin_host.hpp>
#include <curio/engine/rollout.hpp>
#include <curio/version.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

constexpr char kStateMagic[8] = {'C', 'U', 'R', 'I', 'O', 'T', 'R', 'N'};
// Version 2 appends a SHA-256 of every byte before it: a flipped bit anywhere is refused.
constexpr uint32_t kStateVersion = 2;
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
};

void put_u32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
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
  return s + sha256_hex(s);
}

TrainState decode(const std::string& file, const std::string& path) {
  if (file.size() < 12 + kChecksumBytes || std::memcmp(file.data(), kStateMagic, 8) != 0)
    throw Error(path + ": not a curio training state");
  if (uint32_t v; std::memcpy(&v, file.data() + 8, 4), v != kStateVersion)
    throw Error(path + ": training state version " + std::to_string(v) + ", this curio reads " +
                std::to_string(kStateVersion) + "; start afresh without --resume");
  const std::string s = file.substr(0, file.size() - kChecksumBytes);
  if (sha256_hex(s) != file.substr(file.size() - kChecksumBytes))
    throw Error(path + ": checksum mismatch: the training state is corrupted or truncated");
  size_t at = 0;
  auto need = [&](size_t n) {
    // Compared without at + n, which a corrupt 64-bit length would wrap past the end.
    if (n > s.size() - at) throw Error(path + ": truncated training state");
  };
  auto u32 = [&] {
    need(4);
    uint32_t v;
    std::memcpy(&v, s.data() + at, 4);
    at += 4;
    return v;
  };
  auto bytes = [&] {
    need(8);
    uint64_t n;
    std::memcpy(&n, s.data() + at, 8);
    at += 8;
    need(n);
    std::string b = s.substr(at, n);
    at += n;
    return b;
  };
  need(8);
  if (std::memcmp(s.data(), kStateMagic, 8) != 0) throw Error(path + ": not a curio training state");
  at = 8;
  if (const uint32_t v = u32(); v != kStateVersion)
    throw Error(path + ": training state version " + std::to_string(v) + ", this curio reads " +
                std::to_string(kStateVersion));
  TrainState st;
  st.config_hash = bytes();
  st.episodes_done = u32();
  need(12);
  std::memcpy(&st.best_validation, s.data() + at, 8);
  std::memcpy(&st.best_episode, s.data() + at + 8, 4);
  at += 12;
  st.policy_state = bytes();
  st.best_policy_state = bytes();
  st.curves = bytes();
  if (at != s.size()) throw Error(path + ": trailing bytes after the training state");
  return st;
}

std::string yaml_text(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  return out.c_str();
}

// n distinct indices of [0, size), in draw order (a partial Fisher-Yates shuffle).
std::vector<int> sample_images(int size, int n, Rng rng) {
  std::vector<int> all(size);
  for (int i = 0; i < size; ++i) all[i] = i;
  for (int i = 0; i < n; ++i) std::swap(all[i], all[i + rng.below(size - i)]);
  all.resize(n);
  return all;
}

std::string fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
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
          s.x.push_back(std::stod(r[0]));
          s.y.push_back(std::stod(r[c]));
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

}  // namespace

void check_train_state(const std::string& bytes, const std::string& path) { decode(bytes, path); }

std::string training_directory(const Experiment& e) {
  return (fs::path(e.output_dir) / (e.name + "_training")).string();
}

TrainSummary train_policy(const Experiment& e, const TrainOptions& options) {
  if (!e.train.present)
    throw ConfigError(e.file + ": no 'train:' section; curio-train needs one (see experiments/KEYS.md)");
  auto log = spdlog::get("curio.engine") ? spdlog::get("curio.engine") : spdlog::default_logger();
  const TrainingSpec& spec = e.train;
  const fs::path out = training_directory(e);
  const fs::path state_path = out / "train_state.bin";
  // Everything that can refuse the run, before the first episode: the directory (new,
  // or this training's own), the resume state, the checkpoint's folder.
  check_output_directory(out.string(), "training", true, "the training directory");
  const bool have_state = fs::exists(state_path);
  if (options.resume && !have_state)
    throw Error("--resume: no training state '" + state_path.string() +
                "' to continue; run without --resume to start");
  if (!options.resume && have_state && !options.force)
    throw Error("'" + state_path.string() + "' holds an earlier training; pass --resume to "
                "continue it or --force to start afresh");
  if (spec.checkpoint.empty()) throw ConfigError(e.file + ": train.checkpoint is empty");
  {
    const fs::path ck = fs::absolute(spec.checkpoint);
    std::error_code ec;
    fs::create_directories(ck.parent_path(), ec);
    if (fs::is_directory(ck))
      throw Error("train.checkpoint '" + spec.checkpoint + "' is a directory, not a file path");
    const fs::path probe = ck.parent_path() / (".curio-probe." + std::to_string(::getpid()));
    std::ofstream test(probe);
    const bool ok = static_cast<bool>(test << "x");
    test.close();
    fs::remove(probe, ec);
    if (!ok)
      throw Error("train.checkpoint '" + spec.checkpoint + "': its folder '" +
                  ck.parent_path().string() + "' is not writable");
  }
  const SourceState source = source_state();
  if (source.known && !source.clean && !options.allow_dirty)
    throw Error("the source tree '" + source.tree + "' has uncommitted changes (git status); "
                "commit them so that the checkpoint names its code, or pass --allow-dirty "
                "(recorded in the checkpoint's sidecar)");
  if (!source.known)
    log->warn("the source tree's commit is unknown (no git repository at '{}'); the sidecar "
              "records none", source.tree);
  const DirectoryLock lock(out.string(), "curio-train");
  if (!options.resume && have_state) clear_owned_directory(out.string(), "training");
  mark_output_directory(out.string(), "training");
  const std::string cache = (fs::path(cache_directory()) / "features").string();
  const PluginRegistry registry(PluginRegistry::default_directories());

  size_t slot_index = 0;
  for (size_t i = 0; i < e.policies.size(); ++i)
    if (e.policies[i].label == spec.policy) slot_index = i;
  const BoundPlugin policy_slot(registry, PluginKind::policy, e.policies[slot_index],
                                "policies[" + std::to_string(slot_index) + "]", e.base_dir, cache);
  const BoundPlugin vision(registry, PluginKind::visual_system, e.vision, "vision", e.base_dir, cache);
  const BoundPlugin oracle(registry, PluginKind::oracle, e.oracle, "oracle", e.base_dir, cache);

  const Dataset train = materialize_dataset(e.dataset(spec.dataset), false);
  if (train.size() < spec.images_per_episode)
    throw ConfigError(e.file + ": train.dataset '" + spec.dataset + "' has " +
                      std::to_string(train.size()) + " images, fewer than train.images_per_episode");
  Dataset val;
  const bool validate = !spec.validation_dataset.empty();
  if (validate) {
    val = materialize_dataset(e.dataset(spec.validation_dataset), false);
    if (val.size() < spec.validation_folds * spec.validation_images_per_fold)
      throw ConfigError(e.file + ": validation dataset '" + spec.validation_dataset + "' has " +
                        std::to_string(val.size()) + " images, fewer than folds x images_per_fold");
  }

  auto policy = policy_slot.make_policy(e.seed);
  if (!policy->traits().trainable)
    throw ConfigError(e.file + ": policy '" + spec.policy + "' (" + policy_slot.name() +
                      ") is not trainable");
  // What changes the computation only: a corrected output path still resumes.
  const std::string config_hash = computation_hash(e);

  TrainState st;
  st.config_hash = config_hash;
  if (options.resume) {
    st = decode(read_file(state_path.string()), state_path.string());
    if (st.config_hash != config_hash)
      throw ConfigError(state_path.string() +
                        ": written for another configuration; remove it or drop --resume");
    call_plugin(policy_slot.name(), "load_state", [&] { policy->load_state(st.policy_state); });
    log->info("resuming after episode {} of {}", st.episodes_done, spec.episodes);
  } else if (have_state) {
    log->info("starting afresh (--force: replacing {})", state_path.string());
  }

  RolloutOptions ro;
  ro.rounds = e.protocol.rounds;
  ro.dialog_end = e.protocol.dialog_end;
  ro.threshold_floor = e.protocol.threshold_floor;
  ro.training = e.training;
  ro.recognition_every = 0;  // recognition is an evaluation measure, not needed to train

  std::vector<std::string> stat_names;
  const Rng root = Rng(e.seed).derive(0x747261696eull);  // "train"
  const auto t0 = std::chrono::steady_clock::now();
  int run_this_call = 0;
  for (int ep = static_cast<int>(st.episodes_done); ep < spec.episodes; ++ep) {
    if (options.stop_after >= 0 && run_this_call >= options.stop_after) break;
    const Rng ep_rng = root.derive(static_cast<uint64_t>(ep));
    const std::vector<int> images = sample_images(train.size(), spec.images_per_episode, ep_rng.derive(1));
    auto vis = vision.make_vision(ep_rng.derive(2).next_u64(), *train.schema);
    auto ora = oracle.make_oracle(0);
    call_plugin(vision.name(), "prepare", [&] { vis->prepare(train.view); });
    RolloutOptions train_ro = ro;
    train_ro.training_policy = true;
    Agent agent{policy.get(), vis.get(), ora.get(), policy_slot.name(), vision.name(), oracle.name()};
    const EpisodeLog episode = run_episode(train, images, agent, train_ro, ep_rng.derive(3).next_u64());
    double reward = 0.0, recall = 0.0;
    for (const auto& r : episode.rounds) reward += r.reward;
    const FoldCurves curves = curves_of(episode, ro.rounds);
    recall = recall_at(curves, ro.rounds);
    reward /= spec.images_per_episode;
    const auto stats = policy->training_stats();
    if (st.curves.empty()) {
      st.curves = "episode,reward,recall";
      for (const auto& [name, v] : stats) st.curves += "," + name, stat_names.push_back(name);
      st.curves += ",val_recall,val_auc\n";
    } else if (stat_names.empty()) {
      // Resumed: recover the column names from the header.
      const std::string head = st.curves.substr(0, st.curves.find('\n'));
      size_t a = 0;
      int col = 0;
      while (true) {
        const size_t b = head.find(',', a);
        const std::string name = head.substr(a, b == std::string::npos ? b : b - a);
        if (col >= 3 && name != "val_recall" && name != "val_auc") stat_names.push_back(name);
        ++col;
        if (b == std::string::npos) break;
        a = b + 1;
      }
    }
    std::string row = std::to_string(ep + 1) + "," + fixed(reward) + "," + fixed(recall);
    for (const auto& name : stat_names) {
      double v = 0.0;
      for (const auto& [n, x] : stats)
        if (n == name) v = x;
      row += "," + fixed(v);
    }

    // Validation with the greedy policy (EpisodeInfo::training = false).
    const bool last = ep + 1 == spec.episodes;
    std::string val_cells = ",,";
    if (validate && ((ep + 1) % spec.validate_every == 0 || last)) {
      std::vector<double> r_t, auc;
      for (int f = 0; f < spec.validation_folds; ++f) {
        std::vector<int> fold_images;
        for (int j = 0; j < spec.validation_images_per_fold; ++j)
          fold_images.push_back(f * spec.validation_images_per_fold + j);
        const uint64_t fold_seed = Rng(e.seed).derive(0x76616cull).derive(f).next_u64();
        auto v = vision.make_vision(fold_seed, *val.schema);
        call_plugin(vision.name(), "prepare", [&] { v->prepare(val.view); });
        Agent va{policy.get(), v.get(), ora.get(), policy_slot.name(), vision.name(), oracle.name()};
        const FoldCurves c = curves_of(run_episode(val, fold_images, va, ro, fold_seed), ro.rounds);
        r_t.push_back(recall_at(c, ro.rounds));
        auc.push_back(recall_auc(c));
      }
      const double vr = statistic(r_t).mean, va = statistic(auc).mean;
      val_cells = "," + fixed(vr) + "," + fixed(va);
      if (vr > st.best_validation) {
        st.best_validation = vr;
        st.best_episode = ep + 1;
        st.best_policy_state = policy->save_state();
      }
    } else if (!validate && last) {
      st.best_episode = ep + 1;
      st.best_policy_state = policy->save_state();
    }
    st.curves += row + val_cells + "\n";
    st.episodes_done = static_cast<uint32_t>(ep + 1);
    st.policy_state = policy->save_state();
    write_file_atomic(state_path.string(), encode(st));
    write_file_atomic((out / "training_curves.csv").string(), st.curves);
    ++run_this_call;
    if (options.progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / run_this_call * (spec.episodes - ep - 1);
      std::string extra;
      for (const auto& [n, v] : stats) extra += fmt::format(", {} {:.3f}", n, v);
      log->info("episode {}/{}: reward {:.3f}, recall {:.3f}{}{} ({:.1f} s/episode, ETA {:.0f} s)",
                ep + 1, spec.episodes, reward, recall, extra,
                val_cells == ",," ? std::string() : ", validation R@" + std::to_string(ro.rounds) +
                                                       " " + val_cells.substr(1, val_cells.find(',', 1) - 1),
                el / run_this_call, eta);
    }
  }

  TrainSummary summary{static_cast<int>(st.episodes_done), st.best_validation, st.best_episode};
  if (st.episodes_done == static_cast<uint32_t>(spec.episodes) && !st.best_policy_state.empty()) {
    write_file_atomic(spec.checkpoint, st.best_policy_state);
    nlohmann::ordered_json side;
    side["curio_version"] = CURIO_VERSION_STRING;
    side["command"] = options.command;
    side["experiment_file"] = e.file;
    side["seed"] = e.seed;
    side["policy"] = policy_slot.name();
    side["policy_version"] = policy_slot.plugin().version;
    side["episodes"] = spec.episodes;
    side["images_per_episode"] = spec.images_per_episode;
    side["best_episode"] = st.best_episode;
    side["best_validation_recall"] = st.best_validation;
    side["validation_dataset"] = spec.validation_dataset;
    side["config"] = yaml_text(e.resolved);
    side["source"] = {{"tree", source.tree},
                      {"commit", source.known ? source.commit : "unknown"},
                      {"clean", source.known && source.clean},
                      {"allow_dirty", options.allow_dirty}};
    side["policy_params"] = plugin_identity(policy_slot, spec.policy)["params"];
    side["vision_params"] = plugin_identity(vision, e.vision.type)["params"];
    side["datasets"] = {{"train", fs::path(train.directory).filename().string()},
                        {"validation", validate ? fs::path(val.directory).filename().string() : ""}};
    side["training_curves"] = st.curves;
    write_file_atomic(spec.checkpoint + ".json", side.dump(2) + "\n");
    plot_curves(out, st.curves);
    log->info("best checkpoint (episode {}, validation R@{} {:.3f}) written to {}", st.best_episode,
              ro.rounds, st.best_validation, spec.checkpoint);
  }
  return summary;
}

}  // namespace curio
