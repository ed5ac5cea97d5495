// SPDX-License-Identifier: MIT
// curio/policy.hpp: the question-policy plug-in interface.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <curio/beliefs.hpp>
#include <curio/box.hpp>
#include <curio/params.hpp>
#include <curio/question.hpp>
#include <curio/rng.hpp>

namespace curio {

/// Composes the question the engine would ask for a choice, from the agent's own beliefs;
/// lets a policy look at candidate questions before choosing. The returned reference is
/// valid until the next call.
class QuestionComposer {
 public:
  virtual ~QuestionComposer() = default;
  virtual const Question& compose(const QuestionChoice& choice) = 0;
};

/// What a policy may look at in round t of the dialog on one image.
/// Policies never see state names, only distributions.
struct RoundState {
  const GraphMemory* memory = nullptr;      ///< G^m_{i,t-1}
  const std::vector<Box>* boxes = nullptr;  ///< object boxes, K of them
  int image_width = 0;
  int image_height = 0;
  int round = 1;                            ///< t, 1-based
  int budget = 50;                          ///< T
  const Question* last_question = nullptr;  ///< round t-1, or nullptr at t = 1
  const Answer* last_answer = nullptr;
  QuestionComposer* composer = nullptr;  ///< never null during an engine run
  /// G^v: the visual system's beliefs about this image, from before the dialog (what f_v
  /// made the memory's bottom-up entries from); never null during an engine run. The last
  /// field, so that the struct only ever grows at its end.
  const VisualGraph* visual = nullptr;
};

/// The result of the round just played.
struct RoundOutcome {
  const Question* question = nullptr;
  const Answer* answer = nullptr;
  double reward = 0.0;  ///< S_t - S_{t-1}
  double recall = 0.0;  ///< S_t
  bool dialog_over = false;
};

/// Where a policy is in an episode (one fold at evaluation, one training episode).
struct EpisodeInfo {
  int num_images = 0;
  bool training = false;  ///< explore and learn (curio-train), else act greedily
  uint64_t seed = 0;
  /// Synchronous batch training (train.batch_episodes > 1): end_episode() computes this
  /// episode's update but does not apply it; the host takes it with take_update() and
  /// applies a whole batch with apply_updates(). Only for policies with batch_trainable.
  bool defer_update = false;
};

/// What a policy can do; the host checks it against the experiment file.
struct PolicyTraits {
  bool asks_one_hop = true;  ///< may pick a reference object
  bool trainable = false;    ///< learns in end_episode() when EpisodeInfo::training
  /// Implements take_update() and apply_updates(): can train on batches of episodes
  /// whose updates were computed elsewhere (other threads, other MPI ranks).
  bool batch_trainable = false;
};

/// Picks the next question's (target, concept, optional reference).
/// One instance per fold. Call order: configure; then per episode begin_episode, per image
/// begin_image, per round choose then observe, end_episode.
class Policy {
 public:
  Policy() = default;
  Policy(const Policy&) = delete;
  Policy& operator=(const Policy&) = delete;
  virtual ~Policy() = default;

  virtual std::vector<ParamSpec> param_specs() const { return {}; }
  /// Called once, before any episode, with validated parameters; throw ConfigError.
  virtual void configure(const PluginConfig& config) { (void)config; }
  virtual void begin_episode(const EpisodeInfo& episode) { (void)episode; }
  /// Start of an image with K objects: beliefs are as f_v left them.
  virtual void begin_image(int num_objects, int num_concepts) {
    (void)num_objects;
    (void)num_concepts;
  }
  /// Round t: what to ask. Must be deterministic given `rng` and the calls so far.
  virtual QuestionChoice choose(const RoundState& state, Rng& rng) = 0;
  /// The reply and reward of the round just chosen.
  virtual void observe(const RoundOutcome& outcome) { (void)outcome; }
  /// End of an episode; a trainable policy updates itself here when training.
  virtual void end_episode() {}
  /// Named figures of the last training update (e.g. {"entropy", 1.2}, {"value_loss", 0.1}),
  /// logged by curio-train into its curves; empty for policies that do not learn.
  virtual std::vector<std::pair<std::string, double>> training_stats() const { return {}; }
  virtual PolicyTraits traits() const { return {}; }
  /// Learned state (weights, optimiser moments) as bytes, for checkpoints.
  virtual std::string save_state() const { return {}; }
  virtual void load_state(const std::string& bytes) { (void)bytes; }
  /// Batch training, after end_episode() of an episode begun with defer_update: that
  /// episode's update (e.g. its gradient) as bytes, handed over once.
  virtual std::string take_update() { return {}; }
  /// Applies one batch: the updates of its episodes in episode order, each computed from
  /// the state this policy had when the batch began. The result may depend only on these
  /// bytes and their order, so that a batch yields one state whoever ran its episodes.
  virtual void apply_updates(const std::vector<std::string>& updates) { (void)updates; }
};

}  // namespace curio
