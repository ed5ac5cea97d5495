// SPDX-License-Identifier: MIT
// Fixture: a policy whose configure() throws a plain std::runtime_error.
#include <curio/plugin.hpp>
#include <stdexcept>
namespace {
class ThrowsInConfigure final : public curio::Policy {
 public:
  void configure(const curio::PluginConfig&) override {
    throw std::runtime_error("cannot open weights file 'w.bin'");
  }
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(ThrowsInConfigure, "fixture_throws_configure", "0.1.0", "test fixture")
