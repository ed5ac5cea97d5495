// SPDX-License-Identifier: MIT
// curio/engine/training/trainer.hpp: Algorithm 2 - training a learning question policy over
// episodes, with validation, the best checkpoint kept, and exact resumption.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/run/process_group.hpp>
#include <curio/engine/training/training_callback.hpp>

namespace curio {

struct TrainOptions {
  bool resume = false;  ///< continue from train_state.bin; an error when there is none
  bool force = false;   ///< start afresh over an earlier training state
  /// Train from a source tree with uncommitted changes (recorded in the sidecar); without
  /// it such a tree is refused, so that every checkpoint names the code that made it.
  bool allow_dirty = false;
  bool progress = true;
  std::string command;  ///< the command line, recorded beside the checkpoint
  int stop_after = -1;  ///< stop (as if killed) after this many episodes of this call; tests
  /// Threads of this process: a batch's episodes, and one for the validation that runs
  /// beside them. -1: the experiment's `threads`; 0: one per core. Results do not depend on it.
  int threads = -1;
  /// The processes sharing the training (mpirun); null: this process alone.
  ProcessGroup* group = nullptr;
  /// Called on rank 0 after the built-in callbacks, in this order
  /// (curio/engine/training/training_callback.hpp).
  std::vector<std::shared_ptr<TrainingCallback>> extra_callbacks;
};

struct TrainSummary {
  int episodes_done = 0;
  double best_validation = -1.0;  ///< validation R@T of the best checkpoint (-1: none)
  int best_episode = -1;
};

/// For each episode e: n images sampled from train.dataset (a stream derived from the seed
/// and e), a fresh visual system, a rollout with the policy in training mode, then the
/// policy's end_episode() update. With policy_training.batch_episodes B > 1 (or under mpirun) the
/// episodes of a batch run in parallel from one policy state, on this process's threads
/// and on every rank, and their deferred updates are applied together in episode order,
/// so the checkpoint depends on B, never on the thread or process count. Every
/// train.validate_every episodes the greedy policy is evaluated on
/// train.validation_dataset (beside the next episodes when a thread is spare); the best
/// policy state is written to policy_training.checkpoint (with a .json sidecar: command, seed,
/// config, result). After every batch the whole training state goes to train_state.bin
/// (atomic), so a killed run resumed with `resume` ends with the same bytes as one that
/// never stopped. Curves: training_curves.csv and .png/.svg, all in training_directory().
/// The state carries a SHA-256 of its bytes; its resume hash covers what changes the
/// computation, not where files go. The directory is locked for the run
/// (curio/engine/files/output_dir.hpp), and it and the checkpoint's folder are checked for
/// writability before the first episode. Rank 0 writes every file. The loop runs the
/// updates; validation, the state, the checkpoint, the curves and the log lines are its
/// callbacks (curio/engine/training/training_callback.hpp).
TrainSummary train_policy(const Experiment& experiment, const TrainOptions& options);

/// <output_dir>/<experiment>_training: the training state and curves (curio-run's results
/// of the same experiment go to <output_dir>/<experiment>).
std::string training_directory(const Experiment& experiment);

/// Decodes a train_state.bin image and throws curio::Error naming `path` unless it is a
/// complete, uncorrupted state of this version (for tests and fuzzing).
void check_train_state(const std::string& bytes, const std::string& path);

}  // namespace curio
