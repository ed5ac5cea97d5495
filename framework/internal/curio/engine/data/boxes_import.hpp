// SPDX-License-Identifier: MIT
// curio/engine/data/boxes_import.hpp: any photo set with object boxes and attribute labels (the
// paper's ARID format) as a curio dataset.
#pragma once

#include <string>

#include <curio/schema.hpp>

namespace curio {

/// The input file (docs/datasets.md):
///   {"images": [{"file": "a.png",
///                "objects": [{"bbox": [x1, y1, x2, y2],
///                             "labels": {"object": "apple", "color": "red", ...}}]}]}
/// Paths are relative to `images_dir`. Every object needs a label for every concept of
/// `schema`, naming one of its states. Boxes are pixels and must lie inside the image.
struct BoxesImportSummary {
  int images = 0;
  int objects = 0;
};

/// Writes `out_dir`/images (copies) and `out_dir`/scenes.json (CLEVR's scene layout with
/// per-object "bbox", relationships from the boxes, "image_size", and "schema": the schema's
/// name or `schema_ref`). Located ConfigErrors: malformed JSON (line:column), a file path
/// that leaves `images_dir`, a missing, truncated or undecodable image, a box outside its
/// image, an unknown or missing label. Nothing is left on failure. `out_dir` follows
/// curio/engine/files/output_dir.hpp: new or empty, or with `force` an earlier curio dataset.
BoxesImportSummary import_boxes(const std::string& labels_json, const std::string& images_dir,
                                const AttributeSchema& schema, const std::string& schema_ref,
                                const std::string& out_dir, bool force = false);

}  // namespace curio
