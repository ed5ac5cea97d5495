// SPDX-License-Identifier: MIT
// Registers the learned question policy (learned_policy.hpp) as the plug-in `learned`.
#include <curio/plugin.hpp>

#include <curio/learned/learned_policy.hpp>

CURIO_REGISTER_POLICY(curio::learned::LearnedPolicy, "learned", "1.0.0",
                      "LSTM + graph-convolution actor-critic trained by A2C (the paper's policy)")
