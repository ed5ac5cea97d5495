// SPDX-License-Identifier: MIT
// curio/nn/sampling.hpp: categorical and Bernoulli draws and epsilon-greedy choice, on curio::Rng.
#pragma once

#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

namespace curio::nn {

/// Index of the largest entry; ties go to the lowest index (so greedy play is reproducible).
/// Requires a non-empty vector.
int argmax(const ConstVectorRef& v);

/// Index i with probability probs[i] / sum(probs). Entries must be >= 0; all zero draws
/// uniformly. One rng.uniform() per call (or one rng.below() when all are zero).
int sample_categorical(const ConstVectorRef& probs, Rng& rng);

/// true with probability p (clamped to [0, 1]); one rng.uniform() per call.
bool sample_bernoulli(double p, Rng& rng);

/// With probability epsilon a uniformly random index, else argmax(scores). So the argmax is
/// picked with probability 1 - epsilon + epsilon / n (the paper's exploration, epsilon = 0.1
/// in training, 0 at test). `scores` may be probabilities or logits. epsilon <= 0 uses no
/// random number at all.
int epsilon_greedy(const ConstVectorRef& scores, double epsilon, Rng& rng);

/// Probability that epsilon_greedy() returns index i (for log-probabilities in policy
/// gradients): 1 - eps + eps/n for the argmax, eps/n otherwise.
double epsilon_greedy_probability(const ConstVectorRef& scores, double epsilon, int i);

}  // namespace curio::nn
