// SPDX-License-Identifier: MIT
// Unit under test: question_bound (the highest recall any sequence of questions can reach),
// on hand-made scenes whose bound is worked out below, and against an exhaustive search
// over every sequence of questions.
#include <map>
#include <set>

#include <gtest/gtest.h>

#include <curio/clevr/executor.hpp>
#include <curio/core/composer.hpp>
#include <curio/engine/rollout/question_bound.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

OracleReply executor_of(const Scene& truth) {
  return [&truth](const Question& q) { return execute_program(q.program, truth); };
}

QuestionBound bound_of(const Scene& s, const GraphMemory& start,
                       DialogEnd end = DialogEnd::all_known) {
  return question_bound(*s.schema, start, s, testing::boxes_of(s), s.width, s.height, end,
                        executor_of(s));
}

/// The best recall of any sequence of `depth` questions (every target, concept and
/// reference at every step, wrong answers included), by breadth-first search over memories.
std::vector<double> exhaustive_best(const Scene& s, const GraphMemory& start, int depth) {
  const std::vector<Box> boxes = testing::boxes_of(s);
  const int n = s.num_objects(), c = s.schema->num_concepts();
  auto key = [&](const GraphMemory& m) {
    std::vector<int> k;
    for (int o = 0; o < n; ++o)
      for (int a = 0; a < c; ++a) k.push_back(m.known_state(o, a));
    return k;
  };
  std::map<std::vector<int>, GraphMemory> frontier{{key(start), start}};
  std::set<std::vector<int>> seen{key(start)};
  std::vector<double> best{start.recall(s)};
  for (int t = 1; t <= depth; ++t) {
    std::map<std::vector<int>, GraphMemory> next;
    double top = best.back();  // a question may also change nothing
    for (const auto& [_, m] : frontier) {
      if (m.all_one_hot()) continue;  // all_known: this dialog is over
      BeliefComposer composer;
      composer.bind(*s.schema, m, boxes, s.width, s.height);
      for (int k = 0; k < n; ++k)
        for (int a = 0; a < c; ++a)
          for (int j = -1; j < n; ++j) {
            if (j == k) continue;
            const Answer reply = execute_program(composer.compose({k, a, j}).program, s);
            if (!(reply.valid() && reply.concept_index == a && reply.state >= 0)) continue;
            GraphMemory after = m;
            after.apply_answer(k, a, reply.state);
            top = std::max(top, after.recall(s));
            if (seen.insert(key(after)).second) next.emplace(key(after), after);
          }
    }
    // Memories reached earlier stay reachable later (by asking a refused question).
    for (auto& kv : next) frontier.insert(kv);
    best.push_back(top);
  }
  return best;
}

/// Three objects: 0 left and far, 1 in the middle and nearest, 2 right and far.
Scene three_object_scene(const std::vector<std::vector<std::string>>& states) {
  Scene s;
  s.schema = testing::standard_schema();
  s.width = 480;
  s.height = 320;
  testing::add_object(s, {20, 60, 100, 140}, states[0]);
  testing::add_object(s, {200, 200, 260, 260}, states[1]);
  testing::add_object(s, {380, 50, 450, 120}, states[2]);
  testing::relate_by_boxes(s);
  return s;
}

TEST(QuestionBound, BlindFourObjectsTwoLayers) {
  // Objects 0, 1 and 2 are each the extreme of a position word (left-most, closest,
  // right-most), so all 12 of their entries can be asked from a blind memory. Object 3 is
  // none of these, and a one-hop question needs a reference the memory can describe: once
  // object 2 is known, "the closest thing that is left of the large red rubber cylinder" is
  // object 3, whose 4 entries form the second layer.
  const Scene s = testing::four_object_scene();
  GraphMemory blind(*s.schema, s.num_objects());
  const QuestionBound b = bound_of(s, blind);
  EXPECT_EQ(b.entries, 16);
  EXPECT_EQ(b.right_at_start, 0);
  EXPECT_EQ(b.reachable, 16);
  EXPECT_EQ(b.layers, (std::vector<int>{12, 4}));
  EXPECT_DOUBLE_EQ(b.recall_after(0), 0.0);
  EXPECT_DOUBLE_EQ(b.recall_after(10), 10.0 / 16);
  EXPECT_DOUBLE_EQ(b.recall_after(50), 1.0);
}

TEST(QuestionBound, MatchesAnExhaustiveSearchFromABlindMemory) {
  const Scene s = three_object_scene({{"large", "red", "metal", "cube"},
                                      {"small", "red", "metal", "cube"},
                                      {"large", "blue", "rubber", "sphere"}});
  GraphMemory blind(*s.schema, s.num_objects());
  const QuestionBound b = bound_of(s, blind);
  const std::vector<double> best = exhaustive_best(s, blind, 13);
  for (int t = 0; t <= 13; ++t) EXPECT_DOUBLE_EQ(b.recall_after(t), best[t]) << "T = " << t;
}

TEST(QuestionBound, RightBeliefsCountAndAreNotAskedAgain) {
  const Scene s = testing::four_object_scene();
  GraphMemory m(*s.schema, s.num_objects());
  m.set_one_hot(2, 3, s.objects[2].states[3], BeliefSource::bottom_up);  // cylinder: right
  m.set_one_hot(2, 1, s.objects[2].states[1], BeliefSource::bottom_up);  // red: right
  const QuestionBound b = bound_of(s, m);
  EXPECT_EQ(b.right_at_start, 2);
  EXPECT_EQ(b.reachable, 14);
  EXPECT_DOUBLE_EQ(b.recall_after(1), 3.0 / 16);
  const std::vector<double> best = exhaustive_best(s, m, 3);
  for (int t = 0; t <= 3; ++t) EXPECT_DOUBLE_EQ(b.recall_after(t), best[t]) << "T = " << t;
}

TEST(QuestionBound, AWrongBeliefCanBeAskedAboutAndCorrected) {
  // f_v believes object 0 is a sphere (it is a cube). Asking its shape leaves the shape out
  // of the description, so "What shape is the left-most thing?" corrects it.
  const Scene s = testing::four_object_scene();
  GraphMemory m(*s.schema, s.num_objects());
  m.set_one_hot(0, 3, s.schema->concepts[3].index_of("sphere"), BeliefSource::bottom_up);
  const QuestionBound b = bound_of(s, m);
  EXPECT_EQ(b.right_at_start, 0);
  EXPECT_EQ(b.reachable, 16);
}

TEST(QuestionBound, AFullMemoryEndsTheDialogUnderAllKnownOnly) {
  // Every entry one-hot, one of them wrong: under all_known there is no question to ask;
  // under budget or all_confirmed the wrong one can still be corrected.
  const Scene s = testing::four_object_scene();
  GraphMemory m(*s.schema, s.num_objects());
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a)
      m.set_one_hot(k, a, s.objects[k].states[a], BeliefSource::bottom_up);
  m.set_one_hot(0, 0, 1 - s.objects[0].states[0], BeliefSource::bottom_up);  // wrong size
  EXPECT_EQ(bound_of(s, m, DialogEnd::all_known).reachable, 0);
  const QuestionBound b = bound_of(s, m, DialogEnd::budget);
  EXPECT_EQ(b.right_at_start, 15);
  EXPECT_EQ(b.reachable, 1);
  EXPECT_DOUBLE_EQ(b.recall_after(1), 1.0);
}

TEST(QuestionBound, IdenticalTwinsInTheMiddleStayOutOfReach) {
  // Five objects: two identical small grey rubber spheres with one box in the middle of the
  // image (one hides the other). Neither twin is the extreme of any position word, every
  // relation and distance of one is the other's, and so is every state: no question
  // singles either out, and their 8 entries stay out of reach.
  Scene s;
  s.schema = testing::standard_schema();
  s.width = 480;
  s.height = 320;
  testing::add_object(s, {20, 200, 80, 260}, {"large", "red", "metal", "cube"});  // left, near
  testing::add_object(s, {200, 100, 240, 140}, {"small", "gray", "rubber", "sphere"});  // twin
  testing::add_object(s, {200, 100, 240, 140}, {"small", "gray", "rubber", "sphere"});  // twin
  testing::add_object(s, {400, 200, 460, 260}, {"large", "blue", "metal", "cube"});  // right, near
  testing::add_object(s, {200, 10, 280, 60}, {"large", "green", "rubber", "cylinder"});  // far
  testing::relate_by_boxes(s);
  GraphMemory blind(*s.schema, s.num_objects());
  const QuestionBound b = bound_of(s, blind);
  const std::vector<double> best = exhaustive_best(s, blind, 3);
  for (int t = 0; t <= 3; ++t) EXPECT_DOUBLE_EQ(b.recall_after(t), best[t]) << "T = " << t;
  EXPECT_EQ(b.reachable, b.entries - 8);
}

}  // namespace
}  // namespace curio
