// SPDX-License-Identifier: MIT
// curio/engine/run/protocol.hpp: the rules that evaluation (curio-run) and training
// (curio-train) share: which images a fold holds, which seed it starts from, and the
// rollout options an experiment file sets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/rollout_options.hpp>
#include <curio/rng.hpp>

namespace curio {

/// The rollout options of the experiment's protocol and visual-system schedule.
RolloutOptions rollout_options(const Experiment& experiment);

/// Images per fold of a dataset of `size` images: the protocol's when the dataset holds
/// folds x images_per_fold, else with fit_to_data floor(size / folds); 0 when it is too small
/// either way. The product is taken in 64 bits (100000 folds x 50000 images overflows an int).
int fold_size(const Protocol& protocol, long long size);

/// Fold f of a dataset cut into `folds` folds of n images: images [f n, (f + 1) n) are the
/// fold's; those of the other folds are held out (where recognition is measured).
struct FoldImages {
  std::vector<int> fold, heldout;
};
FoldImages fold_images(int folds, int images_per_fold, int fold);

/// The seed of fold f of the dataset named `dataset` under experiment seed `seed`. The same
/// for every policy: paired comparisons start from the same visual-system initialisation.
uint64_t evaluation_fold_seed(uint64_t seed, const std::string& dataset, int fold);

/// The seed of Ours-Partial's one pre-training of the visual system for the evaluated
/// dataset named `dataset` (the `pretrain:` section).
uint64_t pretraining_seed(uint64_t seed, const std::string& dataset);

/// curio-train's validation fold f (its images [f n, (f + 1) n) of the validation set).
uint64_t validation_fold_seed(uint64_t seed, int fold);

/// The random stream of training episode `episode`: its images, its visual system and its
/// rollout derive from this alone, so the episode is the same on any thread or rank.
Rng training_episode_stream(uint64_t seed, int episode);

/// `n` distinct indices of [0, size), in draw order (a partial Fisher-Yates shuffle).
std::vector<int> sample_images(int size, int n, Rng rng);

}  // namespace curio
