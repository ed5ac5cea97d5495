// SPDX-License-Identifier: MIT
// curio/scene.hpp: the oracle graph G^o of one image (the ground truth).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <curio/box.hpp>
#include <curio/schema.hpp>

namespace curio {

/// CLEVR's four spatial relations, in CLEVR's metadata order.
enum class Relation : int { left = 0, right = 1, behind = 2, front = 3 };
inline constexpr int kNumRelations = 4;

inline const char* relation_name(Relation r) {
  static const char* const names[] = {"left", "right", "behind", "front"};
  return names[static_cast<int>(r)];
}
/// Parses a relation name; returns false when it is not one.
inline bool parse_relation(const std::string& s, Relation& out) {
  for (int i = 0; i < kNumRelations; ++i)
    if (s == relation_name(static_cast<Relation>(i))) {
      out = static_cast<Relation>(i);
      return true;
    }
  return false;
}

/// One true object: its box, optional 3-D pose, and one state index per schema concept.
struct SceneObject {
  Box box;
  bool has_box = false;
  std::array<double, 3> position{0, 0, 0};  ///< CLEVR 3d_coords (world units), if known
  bool has_position = false;
  double rotation = 0.0;    ///< CLEVR's stored rotation value (effective yaw in radians)
  std::vector<int> states;  ///< states[a] indexes schema->concepts[a].states
};

/// The oracle graph: objects plus CLEVR's relationship table.
/// relationships[r][i] lists, sorted, every j != i such that object j is `r` of object i.
struct Scene {
  std::shared_ptr<const AttributeSchema> schema;
  std::string image_filename;
  int image_index = 0;
  int width = 0;  ///< image size in pixels (0 when unknown)
  int height = 0;
  std::vector<SceneObject> objects;
  std::array<std::vector<std::vector<int>>, kNumRelations> relationships;

  int num_objects() const { return static_cast<int>(objects.size()); }
  const std::vector<int>& related(int object, Relation r) const {
    return relationships[static_cast<int>(r)][object];
  }
};

}  // namespace curio
