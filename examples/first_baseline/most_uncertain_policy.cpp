// SPDX-License-Identifier: MIT
// docs/tutorial.md, "Your first baseline": ask about the most uncertain entry of the graph
// memory, zero-hop, and never repeat a question the Oracle has refused on this image.
#include <curio/plugin.hpp>
#include <curio/policy_util.hpp>

namespace {

class MostUncertain final : public curio::Policy {
 public:
  // A parameter, so that the experiment can compare the policy with and without the memory
  // of refusals (params: {skip_refused: false}).
  std::vector<curio::ParamSpec> param_specs() const override {
    return {{"skip_refused", curio::ParamType::boolean, "true", false,
             "never ask again a question the Oracle refused on this image"}};
  }
  void configure(const curio::PluginConfig& config) override {
    skip_refused_ = config.get_bool("skip_refused");
  }

  // The memory starts over on every image, and so do the refusals.
  void begin_image(int, int) override { refused_.clear(); }

  curio::QuestionChoice choose(const curio::RoundState& state, curio::Rng& rng) override {
    const curio::GraphMemory& memory = *state.memory;
    curio::QuestionChoice best{0, 0, -1};
    double best_entropy = -1.0;
    for (int k = 0; k < memory.num_objects(); ++k)
      for (int a = 0; a < memory.num_concepts(); ++a) {
        if (memory.is_one_hot(k, a)) continue;  // known already: an answer adds nothing
        const curio::QuestionChoice choice{k, a, -1};
        // The Oracle answers from the true scene: a refused question is refused again.
        if (skip_refused_ && refused_.refused(state, choice)) continue;
        // Ties are broken at random, from the episode's own stream (deterministic per seed).
        const double h = memory.entropy(k, a) + 1e-9 * rng.uniform();
        if (h > best_entropy) best = choice, best_entropy = h;
      }
    return best;
  }

  void observe(const curio::RoundOutcome& outcome) override { refused_.observe(outcome); }

  // Zero-hop only, and nothing to train.
  curio::PolicyTraits traits() const override { return {false, false}; }

 private:
  bool skip_refused_ = true;
  curio::RefusedQuestions refused_;
};

}  // namespace

CURIO_REGISTER_POLICY(MostUncertain, "most_uncertain", "1.0.0",
                      "the most uncertain entry of the memory, never a refused question")
