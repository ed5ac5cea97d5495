// SPDX-License-Identifier: MIT
// Categorical / Bernoulli sampling and epsilon-greedy choice on curio::Rng.
#include <curio/nn/sampling.hpp>

#include <curio/errors.hpp>

namespace curio::nn {

int argmax(const ConstVectorRef& v) {
  if (v.size() == 0) throw Error("nn::argmax: empty vector");
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < v.size(); ++i)
    if (v(i) > v(best)) best = i;  // strict: the first of equal maxima wins
  return static_cast<int>(best);
}

int sample_categorical(const ConstVectorRef& probs, Rng& rng) {
  const Eigen::Index n = probs.size();
  if (n == 0) throw Error("nn::sample_categorical: empty distribution");
  double total = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(probs(i) >= 0.0)) throw Error("nn::sample_categorical: negative or NaN probability");
    total += probs(i);
  }
  if (!(total > 0.0)) return rng.below(static_cast<int>(n));
  double x = rng.uniform() * total;
  for (Eigen::Index i = 0; i < n; ++i) {
    x -= probs(i);
    if (x < 0.0) return static_cast<int>(i);
  }
  // Rounding left x >= 0: the last index with positive mass (never a zero-probability one).
  for (Eigen::Index i = n - 1; i >= 0; --i)
    if (probs(i) > 0.0) return static_cast<int>(i);
  return static_cast<int>(n - 1);
}

bool sample_bernoulli(double p, Rng& rng) { return rng.uniform() < p; }

int epsilon_greedy(const ConstVectorRef& scores, double epsilon, Rng& rng) {
  if (epsilon > 0.0 && rng.uniform() < epsilon) return rng.below(static_cast<int>(scores.size()));
  return argmax(scores);
}

double epsilon_greedy_probability(const ConstVectorRef& scores, double epsilon, int i) {
  const double eps = std::min(1.0, std::max(0.0, epsilon));
  const double uniform = eps / static_cast<double>(scores.size());
  return i == argmax(scores) ? 1.0 - eps + uniform : uniform;
}

}  // namespace curio::nn
