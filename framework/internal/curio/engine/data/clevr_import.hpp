// SPDX-License-Identifier: MIT
// curio/engine/data/clevr_import.hpp: real CLEVR v1.0 scenes and renders as a curio dataset,
// with boxes from each image's own camera (docs/semantics.md, Camera and pixel_coords; Boxes).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace curio {

/// One CLEVR object as the camera fit and the box projection need it.
struct ClevrObjectGeometry {
  std::string shape;                 ///< cube | sphere | cylinder
  std::array<double, 3> position{};  ///< 3d_coords; the "radius" is position[2]
  std::array<double, 3> pixel{};     ///< pixel_coords: px, py (rounded), depth
  double rotation = 0.0;             ///< CLEVR's value; the drawn yaw is this in RADIANS
};

/// A look-at-origin camera (f = 525 px, principal point at the centre, 480 x 320) whose
/// centre is fitted to the objects' pixel_coords by Levenberg-Marquardt on the residuals
/// (px - u, py - v, 100 (depth - z)), starting from CLEVR's base camera.
struct CameraFit {
  std::array<double, 3> center{};
  double rms_px = 0.0;  ///< root-mean-square pixel residual (px and py)
  double max_px = 0.0;
  int iterations = 0;
};
CameraFit fit_clevr_camera(const std::vector<ClevrObjectGeometry>& objects, int width = 480,
                           int height = 320);

/// The amodal box [x1, y1, x2, y2] of an object seen by the fitted camera, clipped to the
/// image: rounded cubes (rotation in radians), cylinders with bevelled rims, exact sphere
/// tangents (curio::render::project_box).
std::array<double, 4> clevr_object_box(const ClevrObjectGeometry& object, const CameraFit& camera,
                                       int width = 480, int height = 320);

struct ClevrImportSummary {
  int scenes = 0;
  int objects = 0;
  double median_rms_px = 0.0;  ///< over scenes
  double max_px = 0.0;         ///< worst object residual over all scenes
};

/// Reads a CLEVR v1.0 scene file and its renders in `images_dir`, and writes a curio
/// dataset to `out_dir`: images/ (the renders, copied byte for byte) and scenes.json (every
/// CLEVR field kept, objects in their original order, plus per object "bbox", per scene
/// "image_size" and "camera_center", and "schema": "clevr"). Every scene, render and
/// number is checked before the dataset appears (the scene reader's rules, 480 x 320
/// decodable renders, believable coordinates, a camera fit within 5 px); located errors
/// otherwise, and nothing is left behind. `out_dir` follows curio/engine/files/output_dir.hpp:
/// new or empty, or with `force` an earlier curio dataset.
ClevrImportSummary import_clevr(const std::string& scenes_json, const std::string& images_dir,
                                const std::string& out_dir, bool force = false);

}  // namespace curio
