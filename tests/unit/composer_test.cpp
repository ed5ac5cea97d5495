// SPDX-License-Identifier: MIT
// Unit under test: BeliefComposer (question text and program from the agent's beliefs).
#include <gtest/gtest.h>

#include <curio/core/composer.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

class ComposerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    boxes_ = testing::boxes_of(scene_);
    memory_.reset(*scene_.schema, scene_.num_objects());
    composer_.bind(*scene_.schema, memory_, boxes_, 480, 320);
  }
  Scene scene_ = testing::four_object_scene();
  std::vector<Box> boxes_;
  GraphMemory memory_;
  BeliefComposer composer_;
};

TEST_F(ComposerTest, ZeroHopUsesPositionAndKnownConceptsExceptTheAskedOne) {
  memory_.apply_answer(0, 1, 1);  // red
  memory_.apply_answer(0, 2, 1);  // metal
  memory_.apply_answer(0, 3, 0);  // cube: the asked concept, so it is not spoken
  const Question& q = composer_.compose({0, 3, -1});
  EXPECT_EQ(q.text, "What shape is the left-most red metal thing?");
  EXPECT_EQ(program_to_string(q.program),
            "query_shape(unique(filter_material[metal](filter_color[red](leftmost(scene())))))");
  EXPECT_EQ(q.position, Position::leftmost);
  EXPECT_EQ(q.program.size(), 6u);
  EXPECT_EQ(q.program[1].inputs, std::vector<int>{0});
}

// The appendix's template fills all four slots: with describe_asked_concept the asked
// concept's known state is a word and a filter too, as a target and never as a reference.
TEST_F(ComposerTest, DescribeAskedConceptSpeaksEveryKnownSlotOfTheTarget) {
  composer_.bind(*scene_.schema, memory_, boxes_, 480, 320, ComposerOptions{true});
  memory_.apply_answer(0, 1, 1);  // red
  memory_.apply_answer(0, 2, 1);  // metal
  memory_.apply_answer(0, 3, 0);  // cube: the asked concept, spoken all the same
  const Question& zero = composer_.compose({0, 3, -1});
  EXPECT_EQ(zero.text, "What shape is the left-most red metal cube?");
  EXPECT_EQ(program_to_string(zero.program),
            "query_shape(unique(filter_shape[cube](filter_material[metal](filter_color[red]("
            "leftmost(scene()))))))");
  memory_.apply_answer(2, 3, 2);  // a reference: cylinder
  const Question& one = composer_.compose({0, 1, 2});
  EXPECT_EQ(one.text.find("What color is the "), 0u) << one.text;
  EXPECT_NE(one.text.find("red metal cube that is"), std::string::npos) << one.text;
  // An unknown asked concept has nothing to say: the same text either way.
  composer_.bind(*scene_.schema, memory_, boxes_, 480, 320, ComposerOptions{true});
  const std::string with = composer_.compose({3, 0, -1}).text;
  composer_.bind(*scene_.schema, memory_, boxes_, 480, 320);
  EXPECT_EQ(with, composer_.compose({3, 0, -1}).text);
}

TEST_F(ComposerTest, ZeroHopWithoutPositionOrBeliefs) {
  const Question& q = composer_.compose({3, 0, -1});
  EXPECT_EQ(q.text, "What size is the thing?");
  EXPECT_EQ(program_to_string(q.program), "query_size(unique(scene()))");
  EXPECT_EQ(q.position, Position::none);
}

TEST_F(ComposerTest, KnownNounIsSpokenLast) {
  memory_.apply_answer(1, 3, 1);  // sphere
  memory_.apply_answer(1, 0, 1);  // small
  const Question& q = composer_.compose({1, 1, -1});
  EXPECT_EQ(q.text, "What color is the closest small sphere?");
  EXPECT_EQ(program_to_string(q.program),
            "query_color(unique(filter_shape[sphere](filter_size[small](closest(scene())))))");
}

TEST_F(ComposerTest, OneHopWithRelationAndClosest) {
  memory_.apply_answer(3, 3, 0);  // target: cube
  memory_.apply_answer(2, 1, 1);  // reference: red
  memory_.apply_answer(2, 3, 2);  // reference: cylinder
  const Question& q = composer_.compose({3, 0, 2});
  // dx = -110/480 beats dy = 60/320: the target is left of the reference, and the nearest
  // of the three objects left of it.
  EXPECT_EQ(q.relation, Relation::left);
  EXPECT_TRUE(q.closest);
  EXPECT_EQ(q.text, "What size is the closest cube that is left of the red cylinder?");
  EXPECT_EQ(program_to_string(q.program),
            "query_size(unique(filter_shape[cube](closest_to(relate[left](unique(filter_shape["
            "cylinder](filter_color[red](scene())))), unique(filter_shape[cylinder](filter_color["
            "red](scene())))))))");
  // The closest_to node reads the relate node and the reference's unique node.
  EXPECT_EQ(q.program[5].function, "closest_to");
  EXPECT_EQ(q.program[5].inputs, (std::vector<int>{4, 3}));
}

TEST_F(ComposerTest, OneHopWithoutClosest) {
  const Question& q = composer_.compose({0, 2, 3});
  // Object 0 is left of 3 but object 1 is nearer to 3.
  EXPECT_EQ(q.relation, Relation::left);
  EXPECT_FALSE(q.closest);
  EXPECT_EQ(q.text, "What material is the thing that is left of the thing?");
  EXPECT_EQ(program_to_string(q.program), "query_material(unique(relate[left](unique(scene()))))");
}

TEST_F(ComposerTest, RejectsInvalidChoices) {
  EXPECT_THROW(composer_.compose({4, 0, -1}), Error);
  EXPECT_THROW(composer_.compose({0, 4, -1}), Error);
  EXPECT_THROW(composer_.compose({0, 0, 0}), Error);
  EXPECT_THROW(composer_.compose({0, 0, 7}), Error);
  EXPECT_THROW(composer_.compose({-1, 0, -1}), Error);
}

TEST_F(ComposerTest, IsDeterministic) {
  memory_.apply_answer(2, 1, 1);
  const std::string first = composer_.compose({2, 3, 1}).text;
  composer_.compose({0, 0, -1});
  EXPECT_EQ(composer_.compose({2, 3, 1}).text, first);
}

}  // namespace
}  // namespace curio
