// SPDX-License-Identifier: MIT
// Boxes-and-labels import (curio/engine/data/boxes_import.hpp).
#include <curio/engine/data/boxes_import.hpp>

#include <filesystem>

#include <nlohmann/json.hpp>

#include <curio/engine/data/dataset.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/spatial.hpp>
#include <curio/vision/image_file.hpp>

#include "core/json_util.hpp"

namespace curio {
namespace fs = std::filesystem;

namespace {

// images[i].file as a path inside --images: relative, no '..', so that a label file cannot
// name /etc/passwd or ../x.
fs::path image_path_inside(const nlohmann::json& im, const std::string& where) {
  const std::string file = im["file"].get<std::string>();
  const fs::path rel_path = fs::path(file).lexically_normal();
  if (file.empty() || rel_path.is_absolute() || *rel_path.begin() == ".." ||
      rel_path.filename().empty() || file.find('\0') != std::string::npos)
    throw ConfigError(where +
                      ".file: expected a path inside --images (relative, no '..'), "
                      "got '" +
                      file + "'");
  return rel_path;
}

// An object's bbox: four numbers, a non-empty box inside the image.
Box object_box(const nlohmann::json& o, const std::string& at, const ImageFileSize& size) {
  if (!o.is_object() || !o.contains("bbox") || !o["bbox"].is_array() || o["bbox"].size() != 4)
    throw ConfigError(at + ".bbox: expected [x1, y1, x2, y2] in pixels");
  Box b;
  try {
    b = {o["bbox"][0].get<double>(), o["bbox"][1].get<double>(), o["bbox"][2].get<double>(),
         o["bbox"][3].get<double>()};
  } catch (const std::exception&) {
    throw ConfigError(at + ".bbox: expected four numbers");
  }
  if (!(b.x1 >= 0 && b.y1 >= 0 && b.x2 <= size.width && b.y2 <= size.height && b.x1 < b.x2 &&
        b.y1 < b.y2))
    throw ConfigError(at + ".bbox: [" + format_general(b.x1) + ", " + format_general(b.y1) + ", " +
                      format_general(b.x2) + ", " + format_general(b.y2) +
                      "] is not a non-empty box inside the " + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + " image");
  return b;
}

// An object's labels as the scene file has them: a known state for every concept of the
// schema, in the schema's order, and no concept the schema lacks.
nlohmann::ordered_json object_labels(const nlohmann::json& o, const std::string& at,
                                     const AttributeSchema& schema) {
  if (!o.contains("labels") || !o["labels"].is_object())
    throw ConfigError(at + ".labels: expected an object of concept: state");
  nlohmann::ordered_json obj;
  for (const auto& [key, value] : o["labels"].items())
    if (schema.index_of(key) < 0)
      throw ConfigError(at + ".labels." + key + ": schema '" + schema.name + "' has no concept '" +
                        key + "'");
  for (const Concept& c : schema.concepts) {
    if (!o["labels"].contains(c.name) || !o["labels"][c.name].is_string())
      throw ConfigError(at + ".labels: missing a state for '" + c.name + "'");
    const std::string state = o["labels"][c.name].get<std::string>();
    if (c.index_of(state) < 0) {
      std::string known;
      for (const auto& s : c.states) known += (known.empty() ? "" : ", ") + s;
      throw ConfigError(at + ".labels." + c.name + ": unknown state '" + state +
                        "'; known: " + known);
    }
    obj[c.name] = state;
  }
  return obj;
}

// The scene of images[i]: its file copied into images/, its objects checked, and the
// spatial relationships computed from their boxes.
nlohmann::ordered_json import_image(const nlohmann::json& im, size_t i, const std::string& name,
                                    const std::string& images_dir, const AttributeSchema& schema,
                                    const fs::path& tmp) {
  const std::string where = name + ": images[" + std::to_string(i) + "]";
  if (!im.is_object() || !im.contains("file") || !im["file"].is_string())
    throw ConfigError(where + ": expected {\"file\": ..., \"objects\": [...]}");
  if (!im.contains("objects") || !im["objects"].is_array() || im["objects"].empty())
    throw ConfigError(where + ".objects: expected a non-empty list of objects");
  const fs::path rel_path = image_path_inside(im, where);
  const fs::path src = fs::path(images_dir) / rel_path;
  ImageFileSize size;
  try {
    size = verify_image_file(src.string());
  } catch (const Error& e) {
    throw ConfigError(where + ".file: " + e.what());
  }
  const std::string target = rel_path.filename().string();
  if (fs::exists(tmp / "images" / target))
    throw ConfigError(where + ".file: a second image named '" + target + "'");
  fs::copy_file(src, tmp / "images" / target);
  nlohmann::ordered_json scene;
  scene["split"] = "import";
  scene["image_index"] = static_cast<int>(i);
  scene["image_filename"] = target;
  scene["image_size"] = {{"width", size.width}, {"height", size.height}};
  std::vector<Box> boxes;
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (size_t k = 0; k < im["objects"].size(); ++k) {
    const nlohmann::json& o = im["objects"][k];
    const std::string at = where + ".objects[" + std::to_string(k) + "]";
    const Box b = object_box(o, at, size);
    nlohmann::ordered_json obj = object_labels(o, at, schema);
    obj["bbox"] = {b.x1, b.y1, b.x2, b.y2};
    boxes.push_back(b);
    objects.push_back(obj);
  }
  scene["objects"] = objects;
  const auto rel = relationships_from_boxes(boxes);
  for (int r = 0; r < kNumRelations; ++r)
    scene["relationships"][relation_name(static_cast<Relation>(r))] = rel[r];
  return scene;
}

}  // namespace

BoxesImportSummary import_boxes(const std::string& labels_json, const std::string& images_dir,
                                const AttributeSchema& schema, const std::string& schema_ref,
                                const std::string& out_dir, bool force) {
  const nlohmann::json in = json_util::parse(read_file(labels_json), labels_json);
  const std::string name = fs::path(labels_json).filename().string();
  if (!in.is_object() || !in.contains("images") || !in["images"].is_array())
    throw ConfigError(name + ": expected an object with an \"images\" list");
  StagingDirectory staging(out_dir, "dataset", force);
  const fs::path tmp(staging.path());
  fs::create_directories(tmp / "images");
  BoxesImportSummary summary;
  nlohmann::ordered_json scenes = nlohmann::ordered_json::array();
  for (size_t i = 0; i < in["images"].size(); ++i) {
    scenes.push_back(import_image(in["images"][i], i, name, images_dir, schema, tmp));
    ++summary.images;
    summary.objects += static_cast<int>(scenes.back()["objects"].size());
  }
  nlohmann::ordered_json file;
  file["info"] = {{"split", "import"}, {"version", "1.0"}, {"source", name}};
  file["schema"] = schema.name;
  // A schema given as a file travels with the dataset ("schema_file", relative to it): the
  // path as typed would resolve only from the folder the import ran in.
  if (is_schema_file_name(schema_ref)) {
    fs::copy_file(schema_ref, tmp / kDatasetSchemaFile, fs::copy_options::overwrite_existing);
    file["schema_file"] = kDatasetSchemaFile;
  }
  file["scenes"] = scenes;
  write_file_atomic((tmp / "scenes.json").string(), file.dump(1) + "\n");
  staging.commit();
  return summary;
}

}  // namespace curio
