// SPDX-License-Identifier: MIT
// The training's built-in callbacks (training/training_callbacks.hpp).
#include "engine/training/training_callbacks.hpp"

#include <chrono>
#include <future>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/io/number_text.hpp>
#include <curio/version.hpp>

#include "engine/training/training_curves.hpp"

namespace curio {
namespace fs = std::filesystem;

std::shared_ptr<spdlog::logger> train_log() {
  return spdlog::get("curio.engine") ? spdlog::get("curio.engine") : spdlog::default_logger();
}

namespace {

void log_episodes(const std::vector<TrainingEpisode>& played, int episodes_done, int episodes,
                  int run_this_call, std::chrono::steady_clock::time_point t0) {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double eta = el / run_this_call * (episodes - episodes_done);
  for (const TrainingEpisode& o : played) {
    std::string extra;
    for (const auto& [name, v] : o.stats) extra += fmt::format(", {} {:.3f}", name, v);
    train_log()->info(
        "episode {}/{}: reward {:.3f}, recall {:.3f}{} ({:.1f} s/episode, ETA {:.0f} s)", o.episode,
        episodes, o.reward, o.recall, extra, el / run_this_call, eta);
  }
}

/// The best policy as the checkpoint, and its sidecar (command, config, code, data, curves).
void write_checkpoint(const Experiment& e, const TrainOptions& options, const TrainState& st,
                      const TrainingRun& run, const SourceState& source, int processes) {
  const TrainingSpec& spec = e.policy_training;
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
  side["config"] = resolved_config(e);
  side["source"] = {{"tree", source.tree},
                    {"commit", source.known ? source.commit : "unknown"},
                    {"clean", source.known && source.clean},
                    {"allow_dirty", options.allow_dirty}};
  side["policy_params"] = plugin_identity(run.policy_slot, spec.policy)["params"];
  side["vision_params"] = plugin_identity(run.vision, e.vision.type)["params"];
  side["datasets"] = {
      {"train", fs::path(run.train.directory).filename().string()},
      {"validation", validate ? fs::path(run.val.directory).filename().string() : ""}};
  side["training_curves"] = st.curves;
  write_file_atomic(checkpoint_sidecar(spec.checkpoint), side.dump(2) + "\n");
}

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
    fill_validation_cells(st_.curves, v.episode,
                          "," + format_fixed(v.recall, 6) + "," + format_fixed(v.auc, 6));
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
    const TrainingSpec& spec = run_.spec;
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
    write_file_atomic(path_.string(), encode_train_state(st_));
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
  BestCheckpoint(const Experiment& e, const TrainOptions& options, const TrainState& st,
                 const TrainingRun& run, SourceState source, int processes,
                 const TrainingCallbacks& all)
      : e_(e),
        options_(options),
        st_(st),
        run_(run),
        source_(std::move(source)),
        processes_(processes),
        all_(all) {}
  void on_training_end(const TrainingEnd& end) override {
    if (!end.finished || st_.best_policy_state.empty()) return;
    write_checkpoint(e_, options_, st_, run_, source_, processes_);
    all_.emit(&TrainingCallback::on_checkpoint,
              CheckpointWritten{run_.spec.checkpoint, st_.best_episode, st_.best_validation});
  }

 private:
  const Experiment& e_;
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

}  // namespace

void install_callbacks(TrainingCallbacks& all, const Experiment& e, const TrainingRun& run,
                       TrainState& st, const TrainOptions& options, const SourceState& source,
                       int threads, int processes, const fs::path& out) {
  all.add(std::make_shared<TrainingCurves>(st, out));
  all.add(std::make_shared<Validation>(run, st, all, threads >= 2));
  all.add(std::make_shared<ResumeState>(st, out / "train_state.bin", all));
  all.add(std::make_shared<BestCheckpoint>(e, options, st, run, source, processes, all));
  all.add(std::make_shared<TrainingLog>(options.progress, run.rollout.dialog.rounds));
  for (const auto& extra : options.extra_callbacks) all.add(extra);
}

}  // namespace curio
