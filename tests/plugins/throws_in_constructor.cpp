// SPDX-License-Identifier: MIT
// Fixture: a policy whose constructor throws.
#include <curio/plugin.hpp>
#include <stdexcept>
namespace {
class ThrowsInConstructor final : public curio::Policy {
 public:
  ThrowsInConstructor() { throw std::runtime_error("out of licences"); }
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(ThrowsInConstructor, "fixture_throws_ctor", "0.1.0", "test fixture")
