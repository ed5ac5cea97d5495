// SPDX-License-Identifier: MIT
// Unit under test: curio::nn sampling (categorical, Bernoulli, argmax, epsilon-greedy).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <curio/nn/sampling.hpp>

namespace curio::nn {
namespace {

// Frequencies of `draws` samples must lie within 5 standard errors of the probabilities.
void expect_frequencies(const std::vector<int>& counts, const std::vector<double>& probs,
                        int draws) {
  for (size_t i = 0; i < probs.size(); ++i) {
    const double f = static_cast<double>(counts[i]) / draws;
    const double se = std::sqrt(probs[i] * (1.0 - probs[i]) / draws);
    EXPECT_NEAR(f, probs[i], 5.0 * se + 1e-12) << "index " << i;
  }
}

TEST(NnSamplingTest, CategoricalFrequenciesFollowTheProbabilities) {
  Rng rng(1);
  Vector w(5);
  w << 0.1, 0.0, 0.2, 0.3, 0.4;
  constexpr int kDraws = 200000;
  std::vector<int> counts(5, 0);
  for (int i = 0; i < kDraws; ++i) ++counts[static_cast<size_t>(sample_categorical(w, rng))];
  EXPECT_EQ(counts[1], 0) << "a zero-probability outcome is never drawn";
  expect_frequencies(counts, {0.1, 0.0, 0.2, 0.3, 0.4}, kDraws);
}

TEST(NnSamplingTest, CategoricalNormalisesWeightsAndHandlesAllZero) {
  Rng rng(2);
  Vector w(2);
  w << 3.0, 1.0;  // unnormalised: 0.75 / 0.25
  constexpr int kDraws = 100000;
  std::vector<int> counts(2, 0);
  for (int i = 0; i < kDraws; ++i) ++counts[static_cast<size_t>(sample_categorical(w, rng))];
  expect_frequencies(counts, {0.75, 0.25}, kDraws);
  Vector zeros = Vector::Zero(4);
  std::vector<int> uniform(4, 0);
  for (int i = 0; i < 40000; ++i) ++uniform[static_cast<size_t>(sample_categorical(zeros, rng))];
  expect_frequencies(uniform, {0.25, 0.25, 0.25, 0.25}, 40000);
  Vector negative(2);
  negative << 0.5, -0.1;
  EXPECT_THROW(sample_categorical(negative, rng), curio::Error);
}

TEST(NnSamplingTest, SameSeedSameDraws) {
  Vector w(3);
  w << 0.2, 0.5, 0.3;
  Rng a(7), b(7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(sample_categorical(w, a), sample_categorical(w, b));
}

TEST(NnSamplingTest, BernoulliFrequency) {
  Rng rng(3);
  constexpr int kDraws = 100000;
  std::vector<int> counts(2, 0);
  for (int i = 0; i < kDraws; ++i) ++counts[sample_bernoulli(0.3, rng) ? 1 : 0];
  expect_frequencies(counts, {0.7, 0.3}, kDraws);
  for (int i = 0; i < 100; ++i) {
    EXPECT_FALSE(sample_bernoulli(0.0, rng));
    EXPECT_TRUE(sample_bernoulli(1.0, rng));
  }
}

TEST(NnSamplingTest, ArgmaxTakesTheFirstOfTies) {
  Vector v(4);
  v << 1, 3, 3, 2;
  EXPECT_EQ(argmax(v), 1);
  EXPECT_THROW(argmax(Vector()), curio::Error);
}

TEST(NnSamplingTest, EpsilonGreedyPicksArgmaxWithOneMinusEpsPlusEpsOverN) {
  Rng rng(4);
  Vector scores(5);
  scores << 0.1, 0.5, -2.0, 0.3, 0.0;  // argmax 1
  constexpr double kEps = 0.3;
  constexpr int kDraws = 200000;
  std::vector<int> counts(5, 0);
  for (int i = 0; i < kDraws; ++i) ++counts[static_cast<size_t>(epsilon_greedy(scores, kEps, rng))];
  const double other = kEps / 5.0;
  const std::vector<double> expected = {other, 1.0 - kEps + other, other, other, other};
  expect_frequencies(counts, expected, kDraws);
  for (int i = 0; i < 5; ++i)
    EXPECT_DOUBLE_EQ(epsilon_greedy_probability(scores, kEps, i), expected[static_cast<size_t>(i)]);
}

TEST(NnSamplingTest, GreedyUsesNoRandomNumbers) {
  Rng rng(5), untouched(5);
  Vector scores(3);
  scores << 0.2, 0.1, 0.7;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(epsilon_greedy(scores, 0.0, rng), 2);
  EXPECT_EQ(rng.next_u64(), untouched.next_u64()) << "epsilon 0 must not advance the stream";
}

}  // namespace
}  // namespace curio::nn
