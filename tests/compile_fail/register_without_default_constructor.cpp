// SPDX-License-Identifier: MIT
// Must not compile: the host can only create plug-ins with a default constructor.
#include <curio/plugin.hpp>
namespace {
class NeedsArgument final : public curio::Policy {
 public:
  explicit NeedsArgument(int level) : level_(level) {}
  curio::QuestionChoice choose(const curio::RoundState&, curio::Rng&) override {
    return {level_, 0, -1};
  }

 private:
  int level_;
};
}  // namespace
CURIO_REGISTER_POLICY(NeedsArgument, "needs_argument", "0.1.0", "compile-fail fixture")
