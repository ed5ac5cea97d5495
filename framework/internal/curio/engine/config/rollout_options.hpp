// SPDX-License-Identifier: MIT
// curio/engine/config/rollout_options.hpp: what a rollout does besides the dialog, and when a
// dialog ends; plain values, so that the rollout needs nothing of the experiment files.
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
  bool enabled = true;                   ///< false: "w/o V", the visual system never learns
  int steps = 50;
  double learning_rate = 1e-4;
  double lr_decay = 0.99;                ///< per image
  int min_labels_per_state = 5;          ///< a concept trains once it has 5 x n_a labels
};

/// What a rollout does besides the dialog; the defaults are the paper's.
struct RolloutOptions {
  int rounds = 50;                   ///< T
  DialogEnd dialog_end = DialogEnd::all_known;
  double threshold_floor = 0.9;
  ComposerOptions composer;          ///< how questions are worded (the bound's too)
  VisionTraining training;
  int recognition_every = 5;         ///< 0: never measure recognition
  bool training_policy = false;      ///< EpisodeInfo::training for the policy
  bool defer_update = false;         ///< EpisodeInfo::defer_update (batch training)
  /// Compute each image's question bound (EpisodeLog::bounds); evaluation does, training not.
  bool question_bound = false;
  /// Visual-system state loaded right after the episode's reset (Ours-Partial); null or
  /// empty: the episode starts from the seeded random initialisation.
  const std::string* initial_vision_state = nullptr;
};

}  // namespace curio
