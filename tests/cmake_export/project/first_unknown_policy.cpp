// SPDX-License-Identifier: MIT
// An out-of-tree policy: a zero-hop question about the first unknown entry of an object
// that has a position word (left-most, ...), so the question can be unambiguous.
#include <curio/plugin.hpp>
#include <curio/spatial.hpp>

namespace {

class FirstUnknown final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState& state, curio::Rng&) override {
    const curio::GraphMemory& m = *state.memory;
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < m.num_objects(); ++k) {
        if (pass == 0 && curio::absolute_position(*state.boxes, k) == curio::Position::none)
          continue;
        for (int a = 0; a < m.num_concepts(); ++a)
          if (!m.is_one_hot(k, a)) return {k, a, -1};
      }
    return {0, 0, -1};
  }
  curio::PolicyTraits traits() const override { return {false, false}; }
};

}  // namespace

CURIO_REGISTER_POLICY(FirstUnknown, "first_unknown", "0.1.0",
                      "zero-hop question about the first unknown entry of a placed object")
