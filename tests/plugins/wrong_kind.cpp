// SPDX-License-Identifier: MIT
// Fixture: a valid Oracle, used where a policy is expected.
#include <curio/plugin.hpp>
namespace {
class AlwaysInvalid final : public curio::Oracle {
 public:
  curio::Answer answer(const curio::Question&, const curio::Scene&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_ORACLE(AlwaysInvalid, "fixture_oracle", "0.1.0", "test fixture")
