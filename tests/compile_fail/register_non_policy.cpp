// SPDX-License-Identifier: MIT
// Must not compile: the registered class is not a curio::Policy.
#include <curio/plugin.hpp>
namespace {
class NotAPolicy {};
}  // namespace
CURIO_REGISTER_POLICY(NotAPolicy, "not_a_policy", "0.1.0", "compile-fail fixture")
