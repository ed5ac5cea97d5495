// SPDX-License-Identifier: MIT
// curio/core/scene_io.hpp: reading and writing scene files in CLEVR 1.0's layout.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <curio/scene.hpp>
#include <curio/schema.hpp>

namespace curio {

/// A parsed scene file: CLEVR's {"info": ..., "scenes": [...]} plus curio's optional
/// per-object "bbox" [x1, y1, x2, y2] and per-file "image_size" / "schema".
struct SceneFile {
  std::string path;
  std::vector<Scene> scenes;
};

/// Whether every object must name a state for every concept. `optional` is for images a
/// person is still to label (curio-ask): a missing concept reads as state -1 (unknown).
enum class LabelPolicy { required, optional };

/// The most objects one image may hold. CLEVR draws 3 to 10; a photo with boxes may have a
/// few dozen. The memory, the question bound and every program grow with the square of the
/// count, so a scene of thousands of objects is refused where it is read, not after minutes.
inline constexpr std::size_t kMaxObjectsPerImage = 100;

/// Parses a CLEVR 1.0 scene file. Every object's attribute (one key per schema concept, e.g.
/// "color") must name a state of `schema`. When a scene has no "relationships", they are
/// derived from boxes (curio/spatial.hpp). Errors are ConfigError located by line:column
/// for malformed JSON and by a JSON path (scenes[3].objects[2].color) otherwise.
SceneFile read_scene_file(const std::string& path, std::shared_ptr<const AttributeSchema> schema,
                          LabelPolicy labels = LabelPolicy::required);
/// The same, from bytes already in memory; `source_name` is used in error messages.
SceneFile parse_scene_json(const std::string& bytes, const std::string& source_name,
                           std::shared_ptr<const AttributeSchema> schema,
                           LabelPolicy labels = LabelPolicy::required);

}  // namespace curio
