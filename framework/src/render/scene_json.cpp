// SPDX-License-Identifier: MIT
// render/scene_json.cpp: sampled scenes as CLEVR 1.0 JSON + boxes (docs/semantics.md, Scene files).

#include <cmath>
#include <curio/render/render.hpp>

namespace curio::render {

namespace {

// Adding 0.0 turns -0.0 (from negated directions) into 0.0, as CLEVR's files have it.
nlohmann::json point_json(const Point3& p) {
  return nlohmann::json::array({p[0] + 0.0, p[1] + 0.0, p[2] + 0.0});
}

nlohmann::json image_size_json(int width, int height) {
  return {{"width", width}, {"height", height}};
}

}  // namespace

nlohmann::json scene_to_json(const SampledScene& scene, const std::string& subset, int image_index,
                             const std::string& image_filename, int width, int height) {
  const Camera cam = scene_camera(scene, width, height);
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& obj : scene.objects) {
    const auto pc = pixel_coords(obj, cam);
    const Box box = clip_box(project_box(obj, cam, BoxModel::rendered), width, height);
    objects.push_back({
        {"shape", shape_name(obj.shape)},
        {"size", obj.size},
        {"color", obj.color},
        {"material", material_name(obj.material)},
        {"3d_coords", point_json(obj.position)},
        // CLEVR writes px and py as integers.
        {"pixel_coords",
         nlohmann::json::array({static_cast<long>(pc[0]), static_cast<long>(pc[1]), pc[2]})},
        {"rotation", obj.rotation},
        {"bbox", nlohmann::json::array({box.x1, box.y1, box.x2, box.y2})},
    });
  }
  const Relationships rel = compute_relationships(scene.objects);
  const Directions dirs = base_directions();
  nlohmann::json j;
  j["split"] = subset;
  j["image_index"] = image_index;
  j["image_filename"] = image_filename;
  j["objects"] = std::move(objects);
  j["relationships"] = {
      {"left", rel.left}, {"right", rel.right}, {"front", rel.front}, {"behind", rel.behind}};
  j["directions"] = {{"left", point_json(dirs.left)},   {"right", point_json(dirs.right)},
                     {"front", point_json(dirs.front)}, {"behind", point_json(dirs.behind)},
                     {"above", point_json(dirs.above)}, {"below", point_json(dirs.below)}};
  j["image_size"] = image_size_json(width, height);
  return j;
}

nlohmann::json scene_file_json(std::vector<nlohmann::json> scenes, const std::string& subset,
                               const std::string& schema_name, int width, int height) {
  nlohmann::json j;
  j["info"] = {{"split", subset},
               {"version", "1.0"},
               // Fixed, so that the same arguments give byte-identical files.
               {"date", "2018-10-29"},
               {"license", "Creative Commons Attribution (CC BY 4.0)"},
               {"generator", "curio-data generate"}};
  j["scenes"] = std::move(scenes);
  j["schema"] = schema_name;
  j["image_size"] = image_size_json(width, height);
  return j;
}

}  // namespace curio::render
