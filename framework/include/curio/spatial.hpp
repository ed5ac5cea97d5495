// SPDX-License-Identifier: MIT
// curio/spatial.hpp: spatial words derived from boxes (docs/semantics.md, Spatial words; a choice:
// the paper only says they come "from bounding box coordinates").
//
// left/right compare box-centre x; front/behind compare box-bottom y (a larger bottom y is
// nearer the camera). Every comparison is strict, so ties stand in neither relation and a
// tie for an extreme position gives no position word.
#pragma once

#include <cmath>
#include <vector>

#include <curio/box.hpp>
#include <curio/scene.hpp>

namespace curio {

/// Absolute position P of an object among all objects of its image.
enum class Position : int { none = 0, leftmost, rightmost, closest, farthest };

inline const char* position_name(Position p) {
  static const char* const names[] = {"none", "leftmost", "rightmost", "closest", "farthest"};
  return names[static_cast<int>(p)];
}
/// The English word of a position ("left-most", ...); "" for none.
inline const char* position_word(Position p) {
  static const char* const words[] = {"", "left-most", "right-most", "closest", "farthest"};
  return words[static_cast<int>(p)];
}

/// True when box b stands in relation r to box a ("b is r of a").
inline bool box_relation_holds(const Box& a, const Box& b, Relation r) {
  switch (r) {
    case Relation::left: return b.center_x() < a.center_x();
    case Relation::right: return b.center_x() > a.center_x();
    case Relation::front: return b.bottom() > a.bottom();
    case Relation::behind: return b.bottom() < a.bottom();
  }
  return false;
}

/// CLEVR-style relationship table from boxes: table[r][i] = sorted j != i that are r of i.
inline std::array<std::vector<std::vector<int>>, kNumRelations> relationships_from_boxes(
    const std::vector<Box>& boxes) {
  std::array<std::vector<std::vector<int>>, kNumRelations> table;
  const int n = static_cast<int>(boxes.size());
  for (int r = 0; r < kNumRelations; ++r) {
    table[r].assign(n, {});
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (j != i && box_relation_holds(boxes[i], boxes[j], static_cast<Relation>(r)))
          table[r][i].push_back(j);
  }
  return table;
}

/// The value an extreme position maximises (so "left-most" maximises -centre x).
inline double position_score(const Box& b, Position p) {
  switch (p) {
    case Position::leftmost: return -b.center_x();
    case Position::rightmost: return b.center_x();
    case Position::closest: return b.bottom();
    case Position::farthest: return -b.bottom();
    case Position::none: break;
  }
  return 0.0;
}

/// True when box k is strictly the extreme of `boxes` for position p.
inline bool is_extreme(const std::vector<Box>& boxes, int k, Position p) {
  const double s = position_score(boxes[k], p);
  for (int j = 0; j < static_cast<int>(boxes.size()); ++j)
    if (j != k && position_score(boxes[j], p) >= s) return false;
  return true;
}

/// P of object k: left-most, right-most, closest, farthest, in that priority, or none.
inline Position absolute_position(const std::vector<Box>& boxes, int k) {
  for (Position p :
       {Position::leftmost, Position::rightmost, Position::closest, Position::farthest})
    if (is_extreme(boxes, k, p)) return p;
  return Position::none;
}

/// R from target k to reference j: the relation along the axis of larger displacement,
/// each axis normalised by the image size (pass 0 to leave an axis unnormalised).
inline Relation relation_between(const Box& target, const Box& reference, double image_width,
                                 double image_height) {
  const double dx =
      (target.center_x() - reference.center_x()) / (image_width > 0 ? image_width : 1.0);
  const double dy =
      (target.bottom() - reference.bottom()) / (image_height > 0 ? image_height : 1.0);
  if (std::fabs(dx) >= std::fabs(dy)) return dx < 0 ? Relation::left : Relation::right;
  return dy > 0 ? Relation::front : Relation::behind;
}

inline double center_distance(const Box& a, const Box& b) {
  return std::hypot(a.center_x() - b.center_x(), a.center_y() - b.center_y());
}

/// L: true when k is strictly the nearest to j (box-centre distance) among all objects that
/// stand in relation r to j.
inline bool is_closest_in_relation(const std::vector<Box>& boxes, int k, int j, Relation r) {
  if (!box_relation_holds(boxes[j], boxes[k], r)) return false;
  const double d = center_distance(boxes[k], boxes[j]);
  for (int i = 0; i < static_cast<int>(boxes.size()); ++i)
    if (i != k && i != j && box_relation_holds(boxes[j], boxes[i], r) &&
        center_distance(boxes[i], boxes[j]) <= d)
      return false;
  return true;
}

}  // namespace curio
