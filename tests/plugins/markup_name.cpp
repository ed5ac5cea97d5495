// SPDX-License-Identifier: MIT
// Fixture: registered with a name that is a path and markup, which would land in results
// folders, manifests and report.html as they are.
#include <curio/plugin.hpp>
namespace {
class Marked final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override { return {}; }
};
}  // namespace
CURIO_REGISTER_POLICY(Marked, "../<b>x</b>", "0.1.0", "test fixture")
