// SPDX-License-Identifier: MIT
// The Random baseline (paper section 5.2): every part of the question uniformly at random.
//
//   target object k ~ U{0..K-1}, concept a ~ U{0..|A|-1},
//   use a reference with probability 1/2 (when K > 1), then j ~ U({0..K-1} \ {k}).
//
// The coin flip mirrors the structure of the question generator (a use-reference decision,
// then which reference); drawing "none" as one of K options instead would make almost
// every question one-hop. It ignores beliefs entirely, including entries already known.
#include <curio/param_table.hpp>
#include <curio/plugin.hpp>

namespace {

class RandomPolicy final : public curio::Policy {
 public:
  RandomPolicy() {
    params_.boolean("one_hop", &one_hop_,
                    "may pick a reference object (false: zero-hop questions only)");
  }
  std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }
  void configure(const curio::PluginConfig& config) override { params_.configure(config); }
  curio::QuestionChoice choose(const curio::RoundState& state, curio::Rng& rng) override {
    const int k = state.memory->num_objects();
    curio::QuestionChoice c;
    c.target = rng.below(k);
    c.concept_index = rng.below(state.memory->num_concepts());
    if (one_hop_ && k > 1) {
      if (rng.uniform() < 0.5) {
        const int r = rng.below(k - 1);  // skip the target's own index
        c.reference = r >= c.target ? r + 1 : r;
      }
    }
    return c;
  }
  curio::PolicyTraits traits() const override { return {one_hop_, false}; }

 private:
  bool one_hop_ = true;
  curio::ParamTable params_;  // after the members it sets
};

}  // namespace

CURIO_REGISTER_POLICY(RandomPolicy, "random", "1.0.0",
                      "target, concept and reference uniformly at random (paper baseline)")
