// SPDX-License-Identifier: MIT
// curio/engine/trainer.hpp: Algorithm 2 - training a learning question policy over
// episodes, with validation, the best checkpoint kept, and exact resumption.
#pragma once

#include <string>

#include <curio/engine/experiment.hpp>

namespace curio {

struct TrainOptions {
  bool resume = false;     ///< continue from <output>/<experiment>/train_state.bin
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
/// training_curves.csv and .png/.svg under <output>/<experiment>/.
TrainSummary train_policy(const Experiment& experiment, const TrainOptions& options);

}  // namespace curio
