// SPDX-License-Identifier: MIT
// Unit under test: BeliefTable and GraphMemory (f_v, f_o, entropy, recall).
#include <cmath>

#include <gtest/gtest.h>

#include <curio/beliefs.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

TEST(GraphMemoryTest, StartsUniformAndUnknown) {
  const auto schema = testing::standard_schema();
  GraphMemory m(*schema, 3);
  EXPECT_EQ(m.num_objects(), 3);
  EXPECT_EQ(m.num_concepts(), 4);
  EXPECT_DOUBLE_EQ(m.beliefs().row(1, 1).sum(), 1.0);
  EXPECT_DOUBLE_EQ(m.beliefs().row(1, 1)(3), 1.0 / 6.0);
  EXPECT_FALSE(m.is_one_hot(0, 0));
  EXPECT_NEAR(m.entropy(2, 1), std::log(6.0), 1e-12);
  EXPECT_NEAR(m.entropy(2, 0), std::log(2.0), 1e-12);
  EXPECT_FALSE(m.all_one_hot());
}

TEST(GraphMemoryTest, ValidAnswerSetsOneHot) {
  const auto schema = testing::standard_schema();
  GraphMemory m(*schema, 2);
  m.apply_answer(1, 3, 2);
  EXPECT_EQ(m.known_state(1, 3), 2);
  EXPECT_EQ(m.source(1, 3), BeliefSource::top_down);
  EXPECT_DOUBLE_EQ(m.beliefs().row(1, 3)(2), 1.0);
  EXPECT_DOUBLE_EQ(m.beliefs().row(1, 3).sum(), 1.0);
  EXPECT_DOUBLE_EQ(m.entropy(1, 3), 0.0);
  EXPECT_FALSE(m.is_one_hot(0, 3));
}

TEST(GraphMemoryTest, BottomUpFiresOnlyAboveThreshold) {
  const auto schema = testing::standard_schema();
  VisualGraph v(*schema, 2);
  v.row(0, 2) << 0.95, 0.05;  // confident: becomes one-hot at rubber
  v.row(1, 2) << 0.1, 0.9;    // exactly at tau: stays a distribution (strict >)
  v.row(0, 0) << 0.3, 0.7;
  GraphMemory m(*schema, 2);
  EXPECT_EQ(m.apply_visual(v, 0.9), 1);
  EXPECT_EQ(m.known_state(0, 2), 0);
  EXPECT_EQ(m.source(0, 2), BeliefSource::bottom_up);
  EXPECT_FALSE(m.is_one_hot(1, 2));
  EXPECT_FALSE(m.is_one_hot(0, 0));
}

TEST(GraphMemoryTest, AnnealedThresholdFollowsThePaper) {
  // tau_i = max(0.9, exp(-i/n)): exp(-1/50) = 0.980 for the first image, 0.9 later.
  EXPECT_NEAR(annealed_threshold(1, 50), std::exp(-1.0 / 50), 1e-15);
  EXPECT_DOUBLE_EQ(annealed_threshold(10, 50), 0.9);
  EXPECT_DOUBLE_EQ(annealed_threshold(50, 50), 0.9);
  EXPECT_DOUBLE_EQ(annealed_threshold(3, 100, 0.5), std::exp(-0.03));
}

TEST(GraphMemoryTest, RecallCountsOnlyOneHotOnTheTrueState) {
  const Scene scene = testing::four_object_scene();
  GraphMemory m(*scene.schema, 4);
  EXPECT_DOUBLE_EQ(m.recall(scene), 0.0);
  m.apply_answer(0, 1, 1);  // object 0 is red: right
  m.apply_answer(1, 1, 1);  // object 1 is blue, memory says red: wrong
  m.apply_answer(2, 3, 2);  // cylinder: right
  EXPECT_DOUBLE_EQ(m.recall(scene), 2.0 / 16.0);
  m.apply_answer(1, 1, 2);  // corrected
  EXPECT_DOUBLE_EQ(m.recall(scene), 3.0 / 16.0);
}

TEST(GraphMemoryTest, ResetForgetsEverything) {
  const auto schema = testing::standard_schema();
  GraphMemory m(*schema, 2);
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 4; ++a) m.apply_answer(k, a, 0);
  EXPECT_TRUE(m.all_one_hot());
  m.reset(*schema, 5);
  EXPECT_EQ(m.num_objects(), 5);
  EXPECT_FALSE(m.is_one_hot(0, 0));
  EXPECT_DOUBLE_EQ(m.beliefs().row(4, 3)(0), 1.0 / 3.0);
}

}  // namespace
}  // namespace curio
