// SPDX-License-Identifier: MIT
// curio/engine/data/dataset.hpp: a curio dataset directory (scenes.json + images/) in memory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <curio/core/scene_io.hpp>
#include <curio/image.hpp>
#include <curio/scene.hpp>
#include <curio/schema.hpp>

namespace curio {

/// Ground truth (for the Oracle and metrics) and the agent's view (images and boxes) of
/// one dataset, index-aligned: scenes[i] belongs to view.images[i].
struct Dataset {
  std::string name;
  std::string directory;
  std::shared_ptr<const AttributeSchema> schema;
  std::vector<Scene> scenes;
  DatasetRef view;
  std::string content_hash;  ///< FNV-1a 64 of scenes.json, hex
  int size() const { return static_cast<int>(scenes.size()); }
};

/// Loads DIR/scenes.json. The schema is `schema_name_or_path` when non-empty, else the
/// file's top-level "schema" field. Every object needs a "bbox" (the agent's proposals).
/// Located ConfigErrors; a missing image file is an error only when `require_images`, and
/// an image whose header gives another size than its scene's is always one. With
/// LabelPolicy::optional objects may lack attribute labels (state -1): photos with boxes
/// that a person labels in curio-ask.
Dataset load_dataset(const std::string& directory, const std::string& schema_name_or_path,
                     const std::string& name, bool require_images,
                     LabelPolicy labels = LabelPolicy::required);

/// A schema named by a file rather than by name (".yaml" or ".yml").
bool is_schema_file_name(const std::string& schema_name_or_path);
/// The copy of a file schema that an imported dataset carries: scenes.json's "schema_file"
/// names it relative to the dataset, and load_dataset reads it from there.
inline constexpr const char* kDatasetSchemaFile = "schema.yaml";

/// The schema DIR/scenes.json names in its top-level "schema" field; empty when it names
/// none. Throws the ConfigError load_dataset would when the file is missing or unreadable.
std::string scenes_file_schema(const std::string& directory);

struct DatasetSpec;  // curio/engine/config/experiment.hpp

/// Where generated datasets and feature caches live: $CURIO_CACHE_DIR, else
/// $XDG_CACHE_HOME/curio, else ~/.cache/curio.
std::string cache_directory();

/// The dataset of a spec: loads `path` when it exists; otherwise renders it there (or in
/// the cache when no path is given) when the spec says how, else a located error.
Dataset materialize_dataset(const DatasetSpec& spec, bool require_images);

/// 64-bit FNV-1a as 16 hex digits (stable identities for caches and manifests).
std::string fnv1a_hex(const std::string& bytes);

}  // namespace curio
