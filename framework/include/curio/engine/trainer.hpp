// SPDX-License-Identifier: MIT
// curio/engine/trainer.hpp: Algorithm 2 - training a learning question policy over
// episodes, with validation, the best checkpoint kept, and exact resumption.
#pragma once

#include <string>

#include <curio/engine/experiment.hpp>

namespace curio {

struct TrainOptions {
  bool resume = false;     ///< continue from train_state.bin; an error when there is none
  bool force = false;      ///< start afresh over an earlier training state
  /// Train from a source tree with uncommitted changes (recorded in the sidecar); without
  /// it such a tree is refused, so that every checkpoint names the code that made it.
  bool allow_dirty = false;
  bool progress = true;
  std::string command;     ///< the command line, recorded beside the checkpoint
  int stop_after = -1;     ///< stop (as if killed) after this many episodes of this call; tests
};

struct TrainSummary {
  int episodes_done = 0;
  double best_validation = -1.0;  ///< validation R@T of the best checkpoint (-1: none)
  int best_episode = -1;
};

/// For each episode e: n images sampled from train.dataset (a stream derived from the seed
/// and e), a fresh visual system, a rollout with the policy in training mode, then the
/// policy's end_episode() update. Every train.validate_every episodes the greedy policy is
/// evaluated on train.validation_dataset; the best policy state is written to
/// train.checkpoint (with a .json sidecar: command, seed, config, result). After every
/// episode the whole training state goes to train_state.bin (atomic), so a killed run
/// resumed with `resume` ends with the same bytes as one that never stopped. Curves:
/// training_curves.csv and .png/.svg, all in training_directory(). The state carries a
/// SHA-256 of its bytes; its resume hash covers what changes the computation, not where
/// files go. The directory is locked for the run (curio/engine/output_dir.hpp), and it and
/// the checkpoint's folder are checked for writability before the first episode.
TrainSummary train_policy(const Experiment& experiment, const TrainOptions& options);

/// <output_dir>/<experiment>_training: the training state and curves (curio-run's results
/// of the same experiment go to <output_dir>/<experiment>).
std::string training_directory(const Experiment& experiment);

/// Decodes a train_state.bin image and throws curio::Error naming `path` unless it is a
/// complete, uncorrupted state of this version (for tests and fuzzing).
void check_train_state(const std::string& bytes, const std::string& path);

}  // namespace curio
