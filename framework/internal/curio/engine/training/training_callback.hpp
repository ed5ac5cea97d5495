// SPDX-License-Identifier: MIT
// curio/engine/training/training_callback.hpp: what watches a training of the question policy
// (Algorithm 2). train_policy() (curio/engine/training/trainer.hpp) runs the updates; validation,
// the resume state, the best checkpoint, the training curves and the log lines are
// callbacks, called in a fixed order: the built-in ones (curves, validation, resume state,
// best checkpoint, log), then those of TrainOptions::extra_callbacks.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <curio/engine/config/experiment.hpp>

namespace curio {

/// One training episode's figures.
struct TrainingEpisode {
  int episode = 0;      ///< 1-based, as training_curves.csv numbers it
  double reward = 0.0;  ///< return per image
  double recall = 0.0;  ///< final recall of the episode's images
  std::vector<std::pair<std::string, double>> stats{};  ///< the policy's training_stats()
};

/// Before the first update of this call; a resumed training starts after episodes_done.
struct TrainingStart {
  const Experiment& experiment;
  std::filesystem::path training_dir;
  int episodes_done = 0;
  int episodes = 0;  ///< policy_training.episodes
};

/// An update is applied: its episodes are played and the policy has learned from them.
struct UpdateDone {
  const std::vector<TrainingEpisode>& played;  ///< this update's episodes, in order
  const std::string& policy_state;             ///< the policy after the update
  int episodes_done = 0;
  int episodes = 0;  ///< policy_training.episodes
};

/// The greedy policy of an episode has been evaluated on the validation folds.
struct ValidationDone {
  const std::string& policy_state;  ///< the policy that was validated
  int episode = 0;
  double recall = 0.0;  ///< mean R@T over the validation folds
  double auc = 0.0;     ///< mean AUC over them
  bool best = false;    ///< better than every earlier validation: the checkpoint to be
};

/// The training state (train_state.bin) is written: a killed training resumes from here.
struct StateSaved {
  std::filesystem::path path;
  int episodes_done = 0;
};

/// The best policy is written to policy_training.checkpoint, with its .json sidecar.
struct CheckpointWritten {
  std::string path;
  int episode = 0;                 ///< the episode it comes from
  double validation_recall = 0.0;  ///< its validation R@T (-1: trained without validation)
};

/// After the last update of this call.
struct TrainingEnd {
  int episodes_done = 0;
  int episodes = 0;
  bool finished = false;  ///< every episode is done (not stopped early, as if killed)
};

/// Hooks of a training; every one does nothing unless overridden. They are called on the
/// process that writes the files (rank 0), on the thread that runs the updates, one at a
/// time; the events a built-in callback produces (a validation, a saved state, a checkpoint)
/// reach every callback while that callback handles another hook. What a hook throws stops
/// the training.
class TrainingCallback {
 public:
  virtual ~TrainingCallback() = default;
  virtual void on_training_start(const TrainingStart&) {}
  virtual void on_update_done(const UpdateDone&) {}
  virtual void on_validation(const ValidationDone&) {}
  virtual void on_state_saved(const StateSaved&) {}
  virtual void on_checkpoint(const CheckpointWritten&) {}
  virtual void on_training_end(const TrainingEnd&) {}
};

}  // namespace curio
