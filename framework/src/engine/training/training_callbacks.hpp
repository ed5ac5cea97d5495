// SPDX-License-Identifier: MIT
// training/training_callbacks.hpp: the callbacks every training runs, in their fixed order
// (the curves, the validation that judges the best policy, the resume state, the best
// checkpoint, the log), then the caller's (private to the trainer).
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <curio/engine/results/manifest.hpp>
#include <curio/engine/training/trainer.hpp>
#include <curio/engine/training/training_callback.hpp>

#include "engine/training/train_state.hpp"
#include "engine/training/training_episodes.hpp"

namespace spdlog {
class logger;
}

namespace curio {

/// The trainer's log: "curio.engine" when the tool made it, else spdlog's default.
std::shared_ptr<spdlog::logger> train_log();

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

/// The built-in callbacks in their fixed order, then options.extra_callbacks. `threads` >= 2
/// lets the validation run beside the next episodes; `source` is what the checkpoint's
/// sidecar records of the code.
void install_callbacks(TrainingCallbacks& all, const Experiment& e, const TrainingRun& run,
                       TrainState& st, const TrainOptions& options, const SourceState& source,
                       int threads, int processes, const std::filesystem::path& out);

}  // namespace curio
