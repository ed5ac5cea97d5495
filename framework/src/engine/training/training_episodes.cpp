// SPDX-License-Identifier: MIT
// The episodes of Algorithm 2 (training/training_episodes.hpp).
#include "engine/training/training_episodes.hpp"

#include <curio/engine/rollout/metrics.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/engine/run/protocol.hpp>
#include <curio/errors.hpp>
#include <curio/io/little_endian.hpp>

namespace curio {

EpisodeOutcome run_training_episode(const TrainingRun& run, Policy& policy, int ep, bool defer) {
  const TrainingSpec& spec = run.spec;
  const Rng ep_rng = training_episode_stream(run.seed, ep);
  const std::vector<int> images =
      sample_images(run.train.size(), spec.images_per_episode, ep_rng.derive(1));
  auto vis = run.vision.make_vision(ep_rng.derive(2).next_u64(), *run.train.schema);
  auto ora = run.oracle.make_oracle(0);
  call_plugin(run.vision.name(), "prepare", [&] { vis->prepare(run.train.view); });
  RolloutOptions ro = run.rollout;
  ro.training_policy = true;
  ro.defer_update = defer;
  const Agent agent{&policy, vis.get(), run.policy_slot.name(), run.vision.name()};
  const Environment env{&run.train, ora.get(), run.oracle.name()};
  const EpisodeLog episode = run_episode(env, images, agent, ro, ep_rng.derive(3).next_u64());
  EpisodeOutcome out;
  for (const auto& r : episode.rounds) out.reward += r.reward;
  out.reward /= spec.images_per_episode;
  out.recall = recall_at(curves_of(episode), episode.budget);
  out.stats = policy.training_stats();
  if (defer)
    out.update =
        call_plugin(run.policy_slot.name(), "take_update", [&] { return policy.take_update(); });
  return out;
}

std::pair<double, double> validate_policy(const TrainingRun& run, const std::string& policy_state) {
  const TrainingSpec& spec = run.spec;
  auto policy = run.policy_slot.make_policy(run.seed);
  call_plugin(run.policy_slot.name(), "load_state", [&] { policy->load_state(policy_state); });
  auto ora = run.oracle.make_oracle(0);
  std::vector<double> r_t, auc;
  for (int f = 0; f < spec.validation_folds; ++f) {
    const std::vector<int> fold_images =
        curio::fold_images(spec.validation_folds, spec.validation_images_per_fold, f).fold;
    const uint64_t fold_seed = validation_fold_seed(run.seed, f);
    auto v = run.vision.make_vision(fold_seed, *run.val.schema);
    call_plugin(run.vision.name(), "prepare", [&] { v->prepare(run.val.view); });
    const Agent va{policy.get(), v.get(), run.policy_slot.name(), run.vision.name()};
    const Environment env{&run.val, ora.get(), run.oracle.name()};
    const FoldCurves c = curves_of(run_episode(env, fold_images, va, run.rollout, fold_seed));
    r_t.push_back(recall_at(c, c.rounds()));
    auc.push_back(recall_auc(c));
  }
  return {statistic(r_t).mean, statistic(auc).mean};
}

std::string encode_outcomes(const std::vector<std::pair<int, EpisodeOutcome>>& outcomes) {
  std::string s;
  append_le(s, outcomes.size(), 4);
  for (const auto& [index, o] : outcomes) {
    append_le(s, static_cast<uint32_t>(index), 4);
    append_le(s, double_bits(o.reward), 8);
    append_le(s, double_bits(o.recall), 8);
    append_le(s, o.stats.size(), 4);
    for (const auto& [name, v] : o.stats) append_le_sized(s, name), append_le(s, double_bits(v), 8);
    append_le_sized(s, o.update);
  }
  return s;
}

void decode_outcomes(const std::string& s, std::vector<EpisodeOutcome>& into) {
  LittleEndianCursor in(s, "training: a truncated batch message from another rank");
  for (uint32_t k = in.u32(); k > 0; --k) {
    const uint32_t index = in.u32();
    if (index >= into.size())
      throw Error("training: a batch message names episode " + std::to_string(index) +
                  " outside the batch");
    EpisodeOutcome& o = into[index];
    o.reward = in.f64();
    o.recall = in.f64();
    for (uint32_t n = in.u32(); n > 0; --n) {
      std::string name = in.sized();
      o.stats.emplace_back(std::move(name), in.f64());
    }
    o.update = in.sized();
  }
}

}  // namespace curio
