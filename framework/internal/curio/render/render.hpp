// SPDX-License-Identifier: MIT
// curio/render/render.hpp: CLEVR-style scene sampling and a small ray caster for curio-data.
//
// Sampling follows CLEVR's render_images.py (docs/semantics.md, Scene sampling) with the
// paper's 5..10 objects per image; rendering replaces Blender/Cycles with analytic primitives,
// soft shadows, matte rubber and mirror metal with one bounce (docs/renderer.md). Sampling and
// rendering are separate so that the same scene can be drawn at any size, and so that tests
// can check the sampling rules without drawing.
#pragma once

#include <array>
#include <cstdint>
#include <curio/box.hpp>
#include <curio/rng.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace curio::render {

using Point3 = std::array<double, 3>;

// ---- vocabulary -----------------------------------------------------------------------------

enum class Shape : int { cube = 0, sphere, cylinder, cuboid, bowl, cone };
enum class Material : int { rubber = 0, metal };
inline constexpr int kNumShapes = 6;

const char* shape_name(Shape s);
const char* material_name(Material m);
/// Parses a name; returns false (leaving `out` alone) when it is not one.
bool parse_shape(const std::string& name, Shape* out);
bool parse_material(const std::string& name, Material* out);

/// One colour of the palette: CLEVR's 8 sRGB values plus curio's pink and orange.
struct PaletteColor {
  const char* name;
  std::array<uint8_t, 3> srgb;  ///< 0-255, red, green, blue
};
/// All 10 colours, CLEVR's order first (gray red blue green brown purple cyan yellow),
/// then pink and orange.
const std::vector<PaletteColor>& palette();
/// The colour called `name`, or nullptr.
const PaletteColor* find_color(const std::string& name);

/// CLEVR's sizes: the "radius" r scales the unit mesh, and the centre sits at height r.
inline constexpr double kLargeRadius = 0.7;
inline constexpr double kSmallRadius = 0.35;

/// The vocabulary one dataset split draws from (docs/semantics.md, Attribute schemas and splits).
struct SplitSpec {
  std::string name;  ///< standard, novel or mixed
  std::vector<Shape> shapes;
  std::vector<std::string> colors;  ///< palette names
  std::vector<Material> materials;
  std::vector<std::string> sizes;  ///< "large", "small"
};
/// The split called `name`; throws std::invalid_argument for an unknown name.
SplitSpec split_spec(const std::string& name);
/// {"standard", "novel", "mixed"}.
const std::vector<std::string>& split_names();

// ---- sampled scenes -------------------------------------------------------------------------

struct SampledObject {
  Shape shape = Shape::cube;
  std::string color;              ///< palette name
  std::array<uint8_t, 3> srgb{};  ///< the palette value of `color`
  Material material = Material::rubber;
  std::string size;              ///< "large" or "small"
  double radius = kLargeRadius;  ///< 0.7 or 0.35
  Point3 position{};             ///< CLEVR 3d_coords: (x, y, r)
  /// CLEVR's stored rotation, a number in [0, 360). Like CLEVR v1.0 (docs/semantics.md, the
  /// "rotation bug") the drawn yaw is this number read as RADIANS, counter-clockwise about +z.
  double rotation = 0.0;
};

/// The three CLEVR lamps, in CLEVR's jitter order.
enum LampIndex : int { kKeyLamp = 0, kBackLamp = 1, kFillLamp = 2 };
inline constexpr int kNumLamps = 3;

struct SampledScene {
  std::vector<SampledObject> objects;  ///< placement order (= CLEVR object ids)
  Point3 camera_center{};              ///< jittered camera centre (the camera looks at 0)
  std::array<Point3, kNumLamps> lamp_positions{};  ///< jittered lamp positions
  int placements = 1;  ///< object placements tried (1 + restarts), for statistics
};

/// CLEVR's base camera location C0 (Blender's default camera; docs/semantics.md, Scene sampling).
inline constexpr Point3 kBaseCameraCenter{7.48113, -6.50764, 5.34367};
/// Base (un-jittered) lamp positions of curio's stand-in for CLEVR's base_scene.blend.
std::array<Point3, kNumLamps> base_lamp_positions();

struct SamplingOptions {
  int min_objects = 5;  ///< the paper's range (CLEVR itself uses 3..10)
  int max_objects = 10;
  double min_dist = 0.25;  ///< minimum surface gap between footprint circles
  double margin = 0.4;     ///< minimum separation along left/right and front/behind
  int max_retries = 50;    ///< position tries per object before the scene restarts
  int min_pixels = 200;    ///< visible pixels every object keeps after occlusion
  /// The visibility check renders its id-buffer at CLEVR's 480x320 whatever size the
  /// images are drawn at, so a seed gives the same scene at every output size.
  int check_width = 480;
  int check_height = 320;
  double camera_jitter = 0.5;  ///< each camera coordinate gets + U(-j, j)
  double lamp_jitter = 1.0;    ///< each lamp coordinate gets + U(-j, j)
  /// Safety valve: give up (std::runtime_error) after this many placements of one scene.
  int max_placements = 100000;
};

/// Draws one scene as render_images.py does (docs/semantics.md, Scene sampling): camera and lamp
/// jitter, N ~ U{min..max}, then per object size, position (with gap and margin rules and
/// restarts), shape, colour, rotation and material, then the visibility check (restart on
/// failure). Only `rng` is consumed, so the result depends on the seed alone.
SampledScene sample_scene(const SplitSpec& split, Rng& rng, const SamplingOptions& options = {});

// ---- camera and boxes -----------------------------------------------------------------------

/// A pinhole camera aimed at the world origin (CLEVR's Track-To constraint).
struct Camera {
  Point3 center{};
  Point3 right{}, down{}, forward{};  ///< camera axes in world coordinates
  double focal = 525.0;               ///< pixels
  double cx = 240.0, cy = 160.0;      ///< principal point, pixel-edge coordinates
  int width = 480, height = 320;

  /// World point -> (x right, y down, depth along the optical axis).
  Point3 to_camera(const Point3& world) const;
  /// World point -> (u, v, depth) with (u, v) in pixel-edge coordinates.
  Point3 project(const Point3& world) const;
};

/// The look-at-origin camera at `center` for a width x height image: f = 525 px scaled by
/// width / 480 (Blender's 35 mm lens on a 32 mm sensor), principal point at the centre.
Camera look_at_camera(const Point3& center, int width, int height);
/// The (jittered) camera of a sampled scene at the given image size.
inline Camera scene_camera(const SampledScene& scene, int width, int height) {
  return look_at_camera(scene.camera_center, width, height);
}

/// CLEVR's pixel_coords [px, py, depth]: the centre projected, px and py rounded to
/// integers (docs/semantics.md, Camera and pixel_coords).
std::array<double, 3> pixel_coords(const SampledObject& object, const Camera& camera);

enum class BoxModel {
  rendered,       ///< the exact extent of the geometry curio draws (rounded edges included)
  clevr_corners,  ///< docs/semantics.md, Boxes: sharp cube corners at +-r, sharp cylinder rims
};
/// The amodal box of an object's projection (occlusion ignored), not clipped.
Box project_box(const SampledObject& object, const Camera& camera,
                BoxModel model = BoxModel::rendered);
/// `box` clipped to [0, width] x [0, height].
Box clip_box(const Box& box, int width, int height);

// ---- directions and relationships -----------------------------------------------------------

/// CLEVR's six cardinal directions from the UN-jittered camera (docs/semantics.md, CLEVR facts).
struct Directions {
  Point3 left, right, front, behind, above, below;
};
Directions base_directions();

/// CLEVR's relationship table, keyed by relation name ("left", "right", "front", "behind"):
/// table[rel][i] = sorted j != i with (X_j - X_i) . d_rel > eps.
struct Relationships {
  std::vector<std::vector<int>> left, right, front, behind;
};
Relationships compute_relationships(const std::vector<SampledObject>& objects, double eps = 0.2);

// ---- rendering ------------------------------------------------------------------------------

struct RenderOptions {
  int width = 480;
  int height = 320;
  int supersample = 2;     ///< n x n samples per pixel (anti-aliasing), 1..8
  int shadow_samples = 2;  ///< shadow rays per lamp per sample (soft area-lamp shadows)
  /// Rows are spread over this many threads (0: hardware concurrency). Every pixel is
  /// computed from its own coordinates only, so the image does not depend on this.
  int threads = 1;
};

/// Draws the scene: an 8-bit, 3-channel image in OpenCV's BGR channel order.
cv::Mat render_scene(const SampledScene& scene, const RenderOptions& options);

/// Flat, shadeless id-buffer (one ray per pixel centre): CV_32S, -1 for the ground,
/// otherwise the index of the nearest object.
cv::Mat render_id_buffer(const SampledScene& scene, int width, int height);
/// Visible pixels of each object in render_id_buffer(scene, width, height).
std::vector<int> visible_pixel_counts(const SampledScene& scene, int width, int height);

// ---- scene files ----------------------------------------------------------------------------

/// One scene in CLEVR's scene format (docs/semantics.md, Scene files) plus curio's "bbox"
/// (the rendered amodal box, clipped) and "image_size".
nlohmann::json scene_to_json(const SampledScene& scene, const std::string& subset, int image_index,
                             const std::string& image_filename, int width, int height);
/// The whole scene file: {"info": {...}, "scenes": [...], "schema": schema_name,
/// "image_size": {...}}. The date is a fixed string so that files are reproducible.
nlohmann::json scene_file_json(std::vector<nlohmann::json> scenes, const std::string& subset,
                               const std::string& schema_name, int width, int height);

}  // namespace curio::render
