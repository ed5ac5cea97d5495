// SPDX-License-Identifier: MIT
// Fixture: a well-formed policy that always asks about object 0's first concept.
#include <curio/plugin.hpp>
namespace {
class GoodPolicy final : public curio::Policy {
 public:
  std::vector<curio::ParamSpec> param_specs() const override {
    return {{"level", curio::ParamType::integer, "3", false, "a number to echo"}};
  }
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(GoodPolicy, "fixture_good", "0.1.0", "test fixture")
