// SPDX-License-Identifier: MIT
// render/vocabulary.cpp: shapes, materials, the 10-colour palette and the three splits.

#include <curio/render/render.hpp>
#include <stdexcept>

namespace curio::render {

namespace {
const char* const kShapeNames[kNumShapes] = {"cube",   "sphere", "cylinder",
                                             "cuboid", "bowl",   "cone"};
const char* const kMaterialNames[2] = {"rubber", "metal"};
}  // namespace

const char* shape_name(Shape s) { return kShapeNames[static_cast<int>(s)]; }
const char* material_name(Material m) { return kMaterialNames[static_cast<int>(m)]; }

bool parse_shape(const std::string& name, Shape* out) {
  for (int i = 0; i < kNumShapes; ++i)
    if (name == kShapeNames[i]) {
      *out = static_cast<Shape>(i);
      return true;
    }
  return false;
}

bool parse_material(const std::string& name, Material* out) {
  for (int i = 0; i < 2; ++i)
    if (name == kMaterialNames[i]) {
      *out = static_cast<Material>(i);
      return true;
    }
  return false;
}

const std::vector<PaletteColor>& palette() {
  // CLEVR's properties.json values, then curio's two extra colours for the Novel split:
  // CSS "hotpink" and "darkorange", chosen to stay apart from red, purple, brown and yellow.
  static const std::vector<PaletteColor> colors = {
      {"gray", {87, 87, 87}},    {"red", {173, 35, 35}},     {"blue", {42, 75, 215}},
      {"green", {29, 105, 20}},  {"brown", {129, 74, 25}},   {"purple", {129, 38, 192}},
      {"cyan", {41, 208, 208}},  {"yellow", {255, 238, 51}}, {"pink", {255, 105, 180}},
      {"orange", {255, 140, 0}},
  };
  return colors;
}

const PaletteColor* find_color(const std::string& name) {
  for (const auto& c : palette())
    if (name == c.name) return &c;
  return nullptr;
}

const std::vector<std::string>& split_names() {
  static const std::vector<std::string> names = {"standard", "novel", "mixed"};
  return names;
}

SplitSpec split_spec(const std::string& name) {
  // The lists match experiments/schemas/<name>.yaml state for state, in the same order.
  SplitSpec spec;
  spec.name = name;
  spec.materials = {Material::rubber, Material::metal};
  spec.sizes = {"large", "small"};
  if (name == "standard") {
    spec.shapes = {Shape::cube, Shape::sphere, Shape::cylinder};
    spec.colors = {"gray", "red", "blue", "green", "yellow", "purple"};
  } else if (name == "novel") {
    spec.shapes = {Shape::cuboid, Shape::bowl, Shape::cone};
    spec.colors = {"pink", "brown", "cyan", "orange"};
  } else if (name == "mixed") {
    spec.shapes = {Shape::cube,   Shape::sphere, Shape::cylinder,
                   Shape::cuboid, Shape::bowl,   Shape::cone};
    spec.colors = {"gray",   "red",  "blue",  "green", "yellow",
                   "purple", "pink", "brown", "cyan",  "orange"};
  } else {
    throw std::invalid_argument("unknown split '" + name + "' (expected standard, novel or mixed)");
  }
  return spec;
}

}  // namespace curio::render
