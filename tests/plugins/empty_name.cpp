// SPDX-License-Identifier: MIT
// Fixture: registered with an empty name.
#include <curio/plugin.hpp>
namespace {
class Nameless final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(Nameless, "", "0.1.0", "test fixture")
