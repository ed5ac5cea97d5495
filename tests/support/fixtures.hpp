// SPDX-License-Identifier: MIT
// Small hand-made schemas and scenes shared by the unit tests.
#pragma once

#include <memory>
#include <vector>

#include <curio/beliefs.hpp>
#include <curio/box.hpp>
#include <curio/policy.hpp>
#include <curio/scene.hpp>
#include <curio/schema.hpp>
#include <curio/spatial.hpp>

namespace curio::testing {

/// The Standard schema, built in code so tests do not depend on the data files.
inline std::shared_ptr<const AttributeSchema> standard_schema() {
  auto s = std::make_shared<AttributeSchema>();
  s->name = "standard";
  s->concepts = {{"size", {"large", "small"}},
                 {"color", {"gray", "red", "blue", "green", "yellow", "purple"}},
                 {"material", {"rubber", "metal"}},
                 {"shape", {"cube", "sphere", "cylinder"}}};
  s->noun = 3;
  return s;
}

/// Adds an object with a box and states given by name, in schema order.
inline void add_object(Scene& scene, Box box, const std::vector<std::string>& states) {
  SceneObject o;
  o.box = box;
  o.has_box = true;
  for (int a = 0; a < scene.schema->num_concepts(); ++a)
    o.states.push_back(scene.schema->concepts[a].index_of(states[a]));
  scene.objects.push_back(o);
}

/// Fills the relationship table from the boxes.
inline void relate_by_boxes(Scene& scene) {
  std::vector<Box> boxes;
  for (const auto& o : scene.objects) boxes.push_back(o.box);
  scene.relationships = relationships_from_boxes(boxes);
}

/// Four objects on a 480x320 image:
///   0: large red metal cube     far left, middle depth
///   1: small blue rubber sphere  centre, nearest the camera
///   2: large red rubber cylinder right, far
///   3: small green metal cube    centre-right, middle depth
inline Scene four_object_scene() {
  Scene s;
  s.schema = standard_schema();
  s.width = 480;
  s.height = 320;
  add_object(s, {20, 120, 100, 200}, {"large", "red", "metal", "cube"});
  add_object(s, {200, 220, 240, 260}, {"small", "blue", "rubber", "sphere"});
  add_object(s, {380, 40, 460, 130}, {"large", "red", "rubber", "cylinder"});
  add_object(s, {290, 150, 330, 190}, {"small", "green", "metal", "cube"});
  relate_by_boxes(s);
  return s;
}

inline std::vector<Box> boxes_of(const Scene& s) {
  std::vector<Box> b;
  for (const auto& o : s.objects) b.push_back(o.box);
  return b;
}

/// What a policy sees in round `round` of a `budget`-round dialog on a 480x320 image.
inline RoundState round_state(const GraphMemory& memory, const std::vector<Box>& boxes,
                              int round = 1, int budget = 50) {
  RoundState s;
  s.memory = &memory;
  s.boxes = &boxes;
  s.image_width = 480;
  s.image_height = 320;
  s.round = round;
  s.budget = budget;
  return s;
}

}  // namespace curio::testing
