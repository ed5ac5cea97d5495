// SPDX-License-Identifier: MIT
// core/scene_io.cpp: CLEVR 1.0 scene files (plus curio's boxes) into Scene values.
//
// Accepted layout (decisions where CLEVR says nothing):
// - file: {"info": {...} (ignored), "scenes": [...], "image_size": {"width", "height"}
//   (optional, the default for every scene), "schema": "<name>" (optional; when present it
//   must equal the schema the file is read with, so a Novel dataset is not read as Standard)}.
// - scene: "image_filename" (a plain file name in images/, never a path) and "image_index"
//   (integer) are required, each unique within the file; an optional
//   "image_size" {"width", "height"} overrides the file's; with neither, width = height = 0
//   (unknown; CLEVR's own files carry no size, their renders are 480 x 320). Sizes are at
//   most kMaxImageSide, and every number must be finite.
// - object: one string per schema concept, keyed by the concept name (with
//   LabelPolicy::optional a concept may be missing: state -1, for curio-ask); optional "3d_coords"
//   [x, y, z], "rotation" (number) and curio's "bbox" [x1, y1, x2, y2] (pixel edges,
//   x1 <= x2, y1 <= y2); "pixel_coords" and any other key are ignored.
// - "relationships" {left, right, behind, front}: when present all four lists are required,
//   with one list per object of indices in range, none naming the object itself and none
//   repeated; they are kept sorted. When absent they are derived from the boxes, which then
//   every object must have.
#include <curio/core/scene_io.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/spatial.hpp>
#include <curio/vision/image_file.hpp>

#include "core/json_util.hpp"

namespace curio {

namespace {

using json_util::Field;

void parse_image_size(const Field& f, int* width, int* height) {
  f.expect_object();
  const Field w = f.at("width");
  const Field h = f.at("height");
  *width = w.get_int();
  *height = h.get_int();
  if (*width < 0 || *width > kMaxImageSide)
    throw w.error("expected 0.." + std::to_string(kMaxImageSide) + " pixels");
  if (*height < 0 || *height > kMaxImageSide)
    throw h.error("expected 0.." + std::to_string(kMaxImageSide) + " pixels");
}

SceneObject parse_object(const Field& f, const AttributeSchema& schema, LabelPolicy labels) {
  f.expect_object();
  SceneObject obj;
  obj.states.assign(schema.num_concepts(), -1);
  for (int a = 0; a < schema.num_concepts(); ++a) {
    const Concept& c = schema.concepts[a];
    if (labels == LabelPolicy::optional && !f.find(c.name)) continue;  // unknown: -1
    const Field value = f.at(c.name);
    const std::string state = value.get_string();
    const int index = c.index_of(state);
    if (index < 0)
      throw value.error("unknown " + c.name + " '" + state + "' for schema '" + schema.name +
                        "'; known states: " + json_util::join(c.states));
    obj.states[a] = index;
  }
  if (auto coords = f.find("3d_coords")) {
    if (coords->size() != 3)
      throw coords->error("expected 3 numbers [x, y, z], got " + std::to_string(coords->size()));
    for (int i = 0; i < 3; ++i) obj.position[i] = (*coords)[i].get_double();
    obj.has_position = true;
  }
  if (auto rotation = f.find("rotation")) obj.rotation = rotation->get_double();
  if (auto bbox = f.find("bbox")) {
    if (bbox->size() != 4)
      throw bbox->error("expected 4 numbers [x1, y1, x2, y2], got " + std::to_string(bbox->size()));
    Box& b = obj.box;
    b.x1 = (*bbox)[0].get_double();
    b.y1 = (*bbox)[1].get_double();
    b.x2 = (*bbox)[2].get_double();
    b.y2 = (*bbox)[3].get_double();
    if (!(b.x1 <= b.x2) || !(b.y1 <= b.y2)) throw bbox->error("expected x1 <= x2 and y1 <= y2");
    obj.has_box = true;
  }
  return obj;
}

void parse_relationships(const Field& f, Scene& scene) {
  f.expect_object();
  const int n = scene.num_objects();
  for (int r = 0; r < kNumRelations; ++r) {
    const Field lists = f.at(relation_name(static_cast<Relation>(r)));
    if (lists.size() != static_cast<std::size_t>(n))
      throw lists.error("expected one list per object (" + std::to_string(n) + "), got " +
                        std::to_string(lists.size()));
    auto& table = scene.relationships[r];
    table.assign(n, {});
    for (int i = 0; i < n; ++i) {
      const Field list = lists[i];
      std::vector<int>& out = table[i];
      out.reserve(list.size());
      for (std::size_t k = 0; k < list.size(); ++k) {
        const Field entry = list[k];
        const int j = entry.get_int();
        if (j < 0 || j >= n)
          throw entry.error("object index " + std::to_string(j) + " out of range (the scene has " +
                            std::to_string(n) + " objects)");
        if (j == i) throw entry.error("object " + std::to_string(i) + " is related to itself");
        out.push_back(j);
      }
      std::sort(out.begin(), out.end());
      if (std::adjacent_find(out.begin(), out.end()) != out.end())
        throw list.error("object index listed twice");
    }
  }
}

Scene parse_scene(const Field& f, const std::shared_ptr<const AttributeSchema>& schema,
                  int default_width, int default_height, LabelPolicy labels) {
  f.expect_object();
  Scene scene;
  scene.schema = schema;
  const Field filename = f.at("image_filename");
  scene.image_filename = filename.get_string();
  // A plain name inside the dataset's images/ folder: never a path that leaves it.
  if (scene.image_filename.empty() || scene.image_filename == "." || scene.image_filename == ".." ||
      scene.image_filename.find('/') != std::string::npos ||
      scene.image_filename.find('\\') != std::string::npos ||
      scene.image_filename.find('\0') != std::string::npos)
    throw filename.error("expected a plain file name (no '/' or '..'), got '" +
                         scene.image_filename + "'");
  scene.image_index = f.at("image_index").get_int();
  scene.width = default_width;
  scene.height = default_height;
  if (auto size = f.find("image_size")) parse_image_size(*size, &scene.width, &scene.height);

  const Field objects = f.at("objects");
  if (objects.size() > kMaxObjectsPerImage)
    throw objects.error("holds " + std::to_string(objects.size()) +
                        " objects; curio takes at most " + std::to_string(kMaxObjectsPerImage) +
                        " per image (the memory and every "
                        "question's program grow with the square of the count)");
  scene.objects.reserve(objects.size());
  for (std::size_t k = 0; k < objects.size(); ++k) {
    scene.objects.push_back(parse_object(objects[k], *schema, labels));
    const SceneObject& o = scene.objects.back();
    // A box is a region of this image with an area: one outside it, of zero area or at
    // 1e300 would give spatial words and crops that mean nothing.
    if (o.has_box) {
      const Box& b = o.box;
      const Field bbox = objects[k].at("bbox");
      if (!(std::isfinite(b.x1) && std::isfinite(b.y1) && std::isfinite(b.x2) &&
            std::isfinite(b.y2)))
        throw bbox.error("expected finite numbers");
      if (!(b.x1 < b.x2) || !(b.y1 < b.y2))
        throw bbox.error("expected a box of positive area (x1 < x2 and y1 < y2)");
      if (scene.width > 0 && scene.height > 0 &&
          (b.x1 < 0 || b.y1 < 0 || b.x2 > scene.width || b.y2 > scene.height))
        throw bbox.error("expected a box inside the " + std::to_string(scene.width) + "x" +
                         std::to_string(scene.height) + " image, got [" + format_general(b.x1) +
                         ", " + format_general(b.y1) + ", " + format_general(b.x2) + ", " +
                         format_general(b.y2) + "]");
    }
  }

  if (auto rel = f.find("relationships")) {
    parse_relationships(*rel, scene);
  } else {
    std::vector<Box> boxes;
    boxes.reserve(scene.objects.size());
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      if (!scene.objects[k].has_box)
        throw f.error("no 'relationships' and objects[" + std::to_string(k) +
                      "] has no 'bbox'; spatial relations need either relationships or a bbox "
                      "on every object");
      boxes.push_back(scene.objects[k].box);
    }
    scene.relationships = relationships_from_boxes(boxes);
  }
  return scene;
}

}  // namespace

SceneFile parse_scene_json(const std::string& bytes, const std::string& source_name,
                           std::shared_ptr<const AttributeSchema> schema, LabelPolicy labels) {
  if (!schema) throw Error("parse_scene_json: no schema given");
  const json_util::Json doc = json_util::parse(bytes, source_name);
  const Field root(doc, source_name);
  root.expect_object();
  if (auto name = root.find("schema")) {
    const std::string declared = name->get_string();
    if (declared != schema->name)
      throw name->error("the file declares schema '" + declared + "' but is read with schema '" +
                        schema->name + "'");
  }
  int width = 0, height = 0;
  if (auto size = root.find("image_size")) parse_image_size(*size, &width, &height);

  SceneFile file;
  file.path = source_name;
  const Field scenes = root.at("scenes");
  file.scenes.reserve(scenes.size());
  std::map<int, std::size_t> index_seen;
  std::map<std::string, std::size_t> file_seen;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    file.scenes.push_back(parse_scene(scenes[s], schema, width, height, labels));
    const Scene& scene = file.scenes.back();
    if (auto [it, fresh] = index_seen.emplace(scene.image_index, s); !fresh)
      throw scenes[s]
          .at("image_index")
          .error("image_index " + std::to_string(scene.image_index) + " repeats scenes[" +
                 std::to_string(it->second) + "]");
    if (auto [it, fresh] = file_seen.emplace(scene.image_filename, s); !fresh)
      throw scenes[s]
          .at("image_filename")
          .error("'" + scene.image_filename + "' repeats scenes[" + std::to_string(it->second) +
                 "]");
  }
  return file;
}

SceneFile read_scene_file(const std::string& path, std::shared_ptr<const AttributeSchema> schema,
                          LabelPolicy labels) {
  return parse_scene_json(read_file(path), path, std::move(schema), labels);
}

}  // namespace curio
