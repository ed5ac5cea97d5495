// SPDX-License-Identifier: MIT
// curio/engine/rollout/agent.hpp: the two sides of Algorithm 1 behind the calls it makes. The agent
// is the policy and the visual system; the environment is the images, their true scenes and
// the Oracle that answers on them (the paper's environment: no policy sees the truth). Each
// call wraps the plug-in's own (call_plugin: an exception inside becomes a PluginError naming
// the plug-in and the call) and checks what comes back, so that the rollout reads as the
// paper's steps.
#pragma once

#include <cstdint>
#include <string>

#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/plugin.hpp>

namespace curio {

/// Throws PluginError when a policy's choice is out of range for the image, or picks a
/// reference although its traits say it asks no one-hop questions.
void check_policy_choice(const QuestionChoice& choice, int num_objects, int num_concepts,
                         bool one_hop_allowed, const std::string& policy_name);

/// G^v of `image` from `vision`, checked against its K boxes and `num_concepts` (PluginError
/// naming `vision_name` otherwise).
void predict_checked(VisualSystem& vision, const std::string& vision_name, const ImageRef& image,
                     int num_concepts, VisualGraph& out);

/// The agent's plug-in instances of one episode and their names (for error messages). Not
/// owning. `policy` may be null where the choices come from outside (EpisodeDialog::ask).
struct Agent {
  Policy* policy = nullptr;
  VisualSystem* vision = nullptr;
  std::string policy_name, vision_name;

  /// The visual system from its seeded initialisation, then `initial_state` when given
  /// (Ours-Partial); the policy told the episode has begun.
  void begin_episode(uint64_t vision_seed, const std::string* initial_state,
                     const EpisodeInfo& episode) const {
    call_plugin(vision_name, "reset", [&] { vision->reset(vision_seed); });
    if (initial_state && !initial_state->empty())
      call_plugin(vision_name, "load_state", [&] { vision->load_state(*initial_state); });
    if (policy) call_plugin(policy_name, "begin_episode", [&] { policy->begin_episode(episode); });
  }
  /// G^v of `image`, checked against its K boxes and the schema's concepts.
  void predict(const ImageRef& image, int num_concepts, VisualGraph& out) const {
    predict_checked(*vision, vision_name, image, num_concepts, out);
  }
  void begin_image(int num_objects, int num_concepts) const {
    if (policy)
      call_plugin(policy_name, "begin_image",
                  [&] { policy->begin_image(num_objects, num_concepts); });
  }
  /// The policy's question for round `state.round`, checked to be legal for the image.
  QuestionChoice choose(const RoundState& state, Rng& rng) const {
    const QuestionChoice c =
        call_plugin(policy_name, "choose", [&] { return policy->choose(state, rng); });
    check_choice(c, state);
    return c;
  }
  /// Throws PluginError unless `choice` is legal for the image of `state` (and, with a
  /// policy, for its traits).
  void check_choice(const QuestionChoice& choice, const RoundState& state) const {
    check_policy_choice(choice, static_cast<int>(state.boxes->size()), state.memory->num_concepts(),
                        !policy || policy->traits().asks_one_hop, policy_name);
  }
  void observe(const RoundOutcome& outcome) const {
    if (policy) call_plugin(policy_name, "observe", [&] { policy->observe(outcome); });
  }
  void end_episode() const {
    if (policy) call_plugin(policy_name, "end_episode", [&] { policy->end_episode(); });
  }
};

/// The environment of one episode: the dataset whose scenes are the truth, and the Oracle
/// that answers on them. Not owning; `oracle` may be null for a host whose Oracle is a person
/// (curio-ask), which then never calls answer().
struct Environment {
  const Dataset* data = nullptr;
  Oracle* oracle = nullptr;
  std::string oracle_name;

  const Scene& truth(int index) const { return data->scenes[static_cast<size_t>(index)]; }
  const ImageRef& image(int index) const { return data->view.images[static_cast<size_t>(index)]; }
  Answer answer(const Question& question, const Scene& truth) const {
    return call_plugin(oracle_name, "answer", [&] { return oracle->answer(question, truth); });
  }
};

}  // namespace curio
