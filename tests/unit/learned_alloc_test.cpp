// SPDX-License-Identifier: MIT
// Unit under test: the learned policy's no-allocation promise (docs/semantics.md, Speed): once an
// image's buffers are warm, a round of choose() + observe() allocates nothing, greedy or
// training. This program replaces malloc/calloc/realloc with counting wrappers around glibc's
// allocator (Eigen and operator new both end in malloc), so it must stay its own binary.
#include <atomic>
#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "support/fixtures.hpp"
#include "support/malloc_counter.hpp"

#include "support/learned_plugin.hpp"

using curio::testing::g_allocations;
using curio::testing::g_counting;

namespace curio::learned {
namespace {

PluginConfig defaults(const Policy& p) {
  PluginConfig c;
  c.seed = 3;
  for (const ParamSpec& s : p.param_specs()) {
    ParamValue v;
    v.type = s.type;
    v.text = s.default_value;
    v.boolean = s.default_value == "true";
    if (s.type == ParamType::integer) v.integer = std::stoll(s.default_value);
    if (s.type == ParamType::number || s.type == ParamType::integer)
      v.number = std::stod(s.default_value);
    c.values[s.name] = v;
  }
  c.values["random_init"].boolean = true;  // untrained: no checkpoint in these tests
  c.values["random_init"].text = "true";
  return c;
}

// Plays `images` images of 8 objects; returns the allocations counted in rounds
// first..T-1 of the last image (the first two rounds of an image may size the ping-pong
// buffers; round T's observe() runs the backward pass).
long allocations_in_rounds(bool training, int images, int first = 3) {
  LearnedPolicy p;
  p.configure(defaults(p));
  AttributeSchema schema;
  for (int a = 0; a < 4; ++a) schema.concepts.push_back({"c" + std::to_string(a), {"x", "y", "z"}});
  std::vector<Box> boxes;
  for (int k = 0; k < 8; ++k) boxes.push_back({40.0 * k, 10.0 * k, 40.0 * k + 30, 10.0 * k + 25});
  GraphMemory m(schema, 8);
  Rng rng(1);
  Question q;
  Answer a;
  a.kind = ReplyKind::invalid_question;  // nothing becomes known: every round is played
  const int rounds = 20;
  long counted = 0;
  p.begin_episode({images, training, 1});
  for (int i = 0; i < images; ++i) {
    p.begin_image(8, 4);
    for (int t = 1; t <= rounds; ++t) {
      const RoundState s = testing::round_state(m, boxes, t, rounds);
      const bool count_this = i == images - 1 && t >= first && t < rounds;
      g_allocations = 0;
      g_counting = count_this;
      const QuestionChoice c = p.choose(s, rng);
      q.choice = c;
      p.observe({&q, &a, 0.0, 0.0, t == rounds});
      g_counting = false;
      if (count_this) counted += g_allocations.load();
    }
  }
  p.end_episode();
  return counted;
}

TEST(LearnedPolicyAllocations, GreedyRoundsAllocateNothing) {
  EXPECT_EQ(allocations_in_rounds(false, 2), 0);
}

TEST(LearnedPolicyAllocations, TrainingRoundsAllocateNothingOnceWarm) {
  // Recorded rounds reuse the caches of the previous image of the same size.
  EXPECT_EQ(allocations_in_rounds(true, 2), 0);
}

TEST(LearnedPolicyAllocations, TheCounterSeesTheFirstImage) {
  // The very first rounds size every buffer: the counter must see that.
  EXPECT_GT(allocations_in_rounds(false, 1, 1), 0);
  EXPECT_GT(allocations_in_rounds(true, 1, 1), 0);
}

}  // namespace
}  // namespace curio::learned
