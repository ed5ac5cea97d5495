// SPDX-License-Identifier: MIT
// curio/engine/agent.hpp: the three plug-ins of one episode behind the calls Algorithm 1
// makes. Each call wraps the plug-in's own (call_plugin: an exception inside becomes a
// PluginError naming the plug-in and the call) and checks what comes back, so that the
// rollout reads as the paper's steps.
#pragma once

#include <cstdint>
#include <string>

#include <curio/engine/plugin_loader.hpp>
#include <curio/plugin.hpp>

namespace curio {

/// Throws PluginError when a policy's choice is out of range for the image, or picks a
/// reference although its traits say it asks no one-hop questions.
void check_policy_choice(const QuestionChoice& choice, int num_objects, int num_concepts,
                         bool one_hop_allowed, const std::string& policy_name);

/// The plug-in instances of one episode and their names (for error messages). Not owning.
struct Agent {
  Policy* policy = nullptr;
  VisualSystem* vision = nullptr;
  Oracle* oracle = nullptr;
  std::string policy_name, vision_name, oracle_name;

  /// The visual system from its seeded initialisation, then `initial_state` when given
  /// (Ours-Partial); the policy told the episode has begun.
  void begin_episode(uint64_t vision_seed, const std::string* initial_state,
                     const EpisodeInfo& episode) const {
    call_plugin(vision_name, "reset", [&] { vision->reset(vision_seed); });
    if (initial_state && !initial_state->empty())
      call_plugin(vision_name, "load_state", [&] { vision->load_state(*initial_state); });
    call_plugin(policy_name, "begin_episode", [&] { policy->begin_episode(episode); });
  }
  /// G^v of `image`, checked against its K boxes and the schema's concepts.
  void predict(const ImageRef& image, int num_concepts, VisualGraph& out) const;
  void begin_image(int num_objects, int num_concepts) const {
    call_plugin(policy_name, "begin_image", [&] { policy->begin_image(num_objects, num_concepts); });
  }
  /// The policy's question for round `state.round`, checked to be legal for the image.
  QuestionChoice choose(const RoundState& state, Rng& rng) const {
    const QuestionChoice c = call_plugin(policy_name, "choose", [&] { return policy->choose(state, rng); });
    check_policy_choice(c, static_cast<int>(state.boxes->size()), state.memory->num_concepts(),
                        policy->traits().asks_one_hop, policy_name);
    return c;
  }
  Answer answer(const Question& question, const Scene& truth) const {
    return call_plugin(oracle_name, "answer", [&] { return oracle->answer(question, truth); });
  }
  void observe(const RoundOutcome& outcome) const {
    call_plugin(policy_name, "observe", [&] { policy->observe(outcome); });
  }
  void end_episode() const {
    call_plugin(policy_name, "end_episode", [&] { policy->end_episode(); });
  }
};

}  // namespace curio
