// SPDX-License-Identifier: MIT
// Fixture: a policy that calls a C++ function no library defines (built without
// --no-undefined, as a plug-in built by hand would be), so dlopen fails on it.
#include <curio/plugin.hpp>
namespace curio::nn {
int missing_layer_size(int width);  // declared, never defined anywhere
}
namespace {
class UsesMissing final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override {
    return {curio::nn::missing_layer_size(1), 0, -1};
  }
};
}  // namespace
CURIO_REGISTER_POLICY(UsesMissing, "fixture_undefined", "0.1.0", "test fixture")
