// SPDX-License-Identifier: MIT
// Unit under test: spatial words from boxes (curio/spatial.hpp).
#include <gtest/gtest.h>

#include <curio/spatial.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

TEST(SpatialTest, RelationsCompareCentreXAndBottomY) {
  const Box a{100, 100, 140, 140}, b{10, 150, 50, 200};  // b: left of a and nearer the camera
  EXPECT_TRUE(box_relation_holds(a, b, Relation::left));
  EXPECT_FALSE(box_relation_holds(a, b, Relation::right));
  EXPECT_TRUE(box_relation_holds(a, b, Relation::front));
  EXPECT_FALSE(box_relation_holds(a, b, Relation::behind));
  EXPECT_TRUE(box_relation_holds(b, a, Relation::right));
  EXPECT_TRUE(box_relation_holds(b, a, Relation::behind));
}

TEST(SpatialTest, TiesStandInNeitherRelation) {
  const Box a{0, 0, 10, 10}, b{0, 0, 10, 10};
  for (int r = 0; r < kNumRelations; ++r)
    EXPECT_FALSE(box_relation_holds(a, b, static_cast<Relation>(r)));
}

TEST(SpatialTest, RelationshipTableListsWhoIsWhereOfWhom) {
  const Scene s = testing::four_object_scene();
  // relationships[left][3] = objects left of object 3 (centre x 310): 0 (60) and 1 (220).
  EXPECT_EQ(s.related(3, Relation::left), (std::vector<int>{0, 1}));
  EXPECT_EQ(s.related(3, Relation::right), (std::vector<int>{2}));
  // in front of object 0 (bottom 200): object 1 (bottom 260).
  EXPECT_EQ(s.related(0, Relation::front), (std::vector<int>{1}));
  EXPECT_EQ(s.related(0, Relation::behind), (std::vector<int>{2, 3}));
}

TEST(SpatialTest, AbsolutePositionUsesPriorityOrder) {
  const auto boxes = testing::boxes_of(testing::four_object_scene());
  EXPECT_EQ(absolute_position(boxes, 0), Position::leftmost);
  EXPECT_EQ(absolute_position(boxes, 1), Position::closest);
  // Object 2 is both right-most and farthest: right-most comes first.
  EXPECT_EQ(absolute_position(boxes, 2), Position::rightmost);
  EXPECT_EQ(absolute_position(boxes, 3), Position::none);
  EXPECT_TRUE(is_extreme(boxes, 2, Position::farthest));
}

TEST(SpatialTest, RelationBetweenUsesTheLargerNormalisedAxis) {
  const Box ref{200, 100, 240, 140};
  // dx = -50/480 = -0.104, dy = +40/320 = 0.125: the vertical axis wins -> front.
  EXPECT_EQ(relation_between({150, 140, 190, 180}, ref, 480, 320), Relation::front);
  // Unnormalised the horizontal axis would win.
  EXPECT_EQ(relation_between({150, 140, 190, 180}, ref, 0, 0), Relation::left);
  EXPECT_EQ(relation_between({300, 90, 340, 130}, ref, 480, 320), Relation::right);
  EXPECT_EQ(relation_between({200, 20, 240, 60}, ref, 480, 320), Relation::behind);
}

TEST(SpatialTest, ClosestAmongThoseInTheRelation) {
  const auto boxes = testing::boxes_of(testing::four_object_scene());
  // Left of object 3: objects 0 and 1; object 1 is nearer to 3.
  EXPECT_TRUE(is_closest_in_relation(boxes, 1, 3, Relation::left));
  EXPECT_FALSE(is_closest_in_relation(boxes, 0, 3, Relation::left));
  // Object 2 is not left of 3 at all.
  EXPECT_FALSE(is_closest_in_relation(boxes, 2, 3, Relation::left));
}

}  // namespace
}  // namespace curio
