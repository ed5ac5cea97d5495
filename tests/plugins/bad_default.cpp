// SPDX-License-Identifier: MIT
// Fixture: a policy whose own declaration is wrong: the default of an integer param is not an
// integer. The host must blame the plug-in, not the experiment file that never set the key.
#include <curio/plugin.hpp>
namespace {
class BadDefault final : public curio::Policy {
 public:
  std::vector<curio::ParamSpec> param_specs() const override {
    return {{"level", curio::ParamType::integer, "many", false, "an integer with a bad default"}};
  }
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(BadDefault, "fixture_bad_default", "0.1.0", "test fixture: a bad default")
