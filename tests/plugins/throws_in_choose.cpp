// SPDX-License-Identifier: MIT
// Fixture: a policy whose choose() throws.
#include <curio/plugin.hpp>
#include <stdexcept>
namespace {
class ThrowsInChoose final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override {
    throw std::logic_error("no objects to choose from");
  }
};
}  // namespace
CURIO_REGISTER_POLICY(ThrowsInChoose, "fixture_throws_choose", "0.1.0", "test fixture")
