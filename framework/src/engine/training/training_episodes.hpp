// SPDX-License-Identifier: MIT
// training/training_episodes.hpp: the episodes of Algorithm 2 and the greedy validation of a
// policy, and the episodes' outcomes as the bytes that cross MPI ranks (private to the trainer).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/rollout_options.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/policy.hpp>

namespace curio {

/// What one training episode gives the host: its figures, and with a deferred update the
/// policy's bytes for apply_updates().
struct EpisodeOutcome {
  double reward = 0.0;  ///< return per image
  double recall = 0.0;  ///< final recall of the episode's images
  std::vector<std::pair<std::string, double>> stats;
  std::string update;
};

/// What every episode and every validation reads; shared by the worker threads, never
/// written while they run.
struct TrainingRun {
  uint64_t seed;             ///< the experiment's: every episode's streams derive from it
  const TrainingSpec& spec;  ///< policy_training:
  const BoundPlugin& policy_slot;
  const BoundPlugin& vision;
  const BoundPlugin& oracle;
  const Dataset& train;
  const Dataset& val;
  RolloutOptions rollout;
};

/// Episode `ep` of Algorithm 2: its images and its fresh visual system come from streams
/// derived from the seed and ep alone, so it is the same episode on any thread or rank.
/// With `defer` the policy keeps its update for apply_updates() (a batch), in the outcome.
EpisodeOutcome run_training_episode(const TrainingRun& run, Policy& policy, int ep, bool defer);

/// The greedy policy of `policy_state` on the validation folds: mean R@T and mean AUC.
std::pair<double, double> validate_policy(const TrainingRun& run, const std::string& policy_state);

/// Outcomes cross MPI ranks as bytes: (index, reward, recall, stats, update) records, all
/// little-endian. decode_outcomes puts each into `into` at its index, refusing an index
/// outside it or a truncated message.
std::string encode_outcomes(const std::vector<std::pair<int, EpisodeOutcome>>& outcomes);
void decode_outcomes(const std::string& bytes, std::vector<EpisodeOutcome>& into);

}  // namespace curio
