// SPDX-License-Identifier: MIT
// curio/engine/config/rollout_options.hpp: how a dialog runs (DialogSettings) and what a rollout
// does besides; plain values, so that the rollout needs nothing of the experiment files.
#pragma once

#include <string>

#include <curio/beliefs.hpp>
#include <curio/core/composer.hpp>

namespace curio {

/// When an image's dialog stops before its budget T.
enum class DialogEnd {
  budget,         ///< only at T
  all_known,      ///< once every memory entry is one-hot (the paper's reading; the default)
  all_confirmed,  ///< once every entry is one-hot from an Oracle answer (beliefs the visual
                  ///< system set must be asked about, which lets a wrong one be corrected)
};
const char* dialog_end_name(DialogEnd d);

/// The dialog of `memory`'s image is over by rule `end` (before the budget).
inline bool dialog_done(const GraphMemory& memory, DialogEnd end) {
  switch (end) {
    case DialogEnd::budget: return false;
    case DialogEnd::all_known: return memory.all_one_hot();
    case DialogEnd::all_confirmed: return memory.all_confirmed();
  }
  return false;
}

/// The visual system's update schedule after each image (paper appendix).
struct VisionTraining {
  bool enabled = true;  ///< false: "w/o V", the visual system never learns
  int steps = 50;
  double learning_rate = 1e-4;
  double lr_decay = 0.99;        ///< per image
  int min_labels_per_state = 5;  ///< a concept trains once it has 5 x n_a labels
};

/// How each image's dialog runs, wherever it runs: an evaluation's folds and a training's
/// episodes (an experiment's protocol: and vision_training:, Experiment::dialog_settings())
/// and a person's curio-ask session (AskConfig). One type, so that they cannot drift apart;
/// the defaults are the paper's.
struct DialogSettings {
  int rounds = 50;                              ///< T, the question budget per image
  DialogEnd dialog_end = DialogEnd::all_known;  ///< when a dialog stops before T
  double threshold_floor = 0.9;                 ///< tau_i = max(floor, exp(-i/n))
  ComposerOptions composer;                     ///< how questions are worded (the bound's too)
  VisionTraining training;                      ///< the visual system's update after each image
};

/// What a rollout does: the dialog, and what it measures and tells the policy besides.
struct RolloutOptions {
  DialogSettings dialog;
  int recognition_every = 5;     ///< 0: never measure recognition
  bool training_policy = false;  ///< EpisodeInfo::training for the policy
  bool defer_update = false;     ///< EpisodeInfo::defer_update (batch training)
  /// Compute each image's question bound (EpisodeLog::bounds); evaluation does, training not.
  bool question_bound = false;
  /// Visual-system state loaded right after the episode's reset (Ours-Partial); null or
  /// empty: the episode starts from the seeded random initialisation.
  const std::string* initial_vision_state = nullptr;
};

}  // namespace curio
