// SPDX-License-Identifier: MIT
// render/sampler.cpp: CLEVR's scene sampling (render_images.py; docs/semantics.md, Scene sampling).

#include <algorithm>
#include <cmath>
#include <curio/render/render.hpp>
#include <stdexcept>

#include "render/vec3.hpp"

namespace curio::render {

Directions base_directions() {
  // From the un-jittered camera: CLEVR computes them before Blender applies the jitter to
  // the camera matrix, so every v1.0 scene has these (docs/semantics.md, CLEVR facts).
  const Camera cam = look_at_camera(kBaseCameraCenter, 480, 320);
  const Vec3 fwd(cam.forward), right(cam.right);
  const Vec3 behind = normalize(Vec3(fwd.x, fwd.y, 0));
  const Vec3 r = normalize(Vec3(right.x, right.y, 0));
  Directions d;
  d.behind = behind.point();
  d.front = (-behind).point();
  d.right = r.point();
  d.left = (-r).point();
  d.above = {0, 0, 1};
  d.below = {0, 0, -1};
  return d;
}

Relationships compute_relationships(const std::vector<SampledObject>& objects, double eps) {
  const Directions dirs = base_directions();
  const int n = static_cast<int>(objects.size());
  auto table = [&](const Point3& dir) {
    std::vector<std::vector<int>> rel(n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec3 delta = Vec3(objects[j].position) - Vec3(objects[i].position);
        if (dot(delta, Vec3(dir)) > eps) rel[i].push_back(j);
      }
    return rel;
  };
  Relationships r;
  r.left = table(dirs.left);
  r.right = table(dirs.right);
  r.front = table(dirs.front);
  r.behind = table(dirs.behind);
  return r;
}

namespace {

// CLEVR's rand(L): a uniform offset in (-L, L).
double jitter(Rng& rng, double amount) { return 2.0 * (rng.uniform() - 0.5) * amount; }

/// One placement attempt of all n objects (CLEVR's add_random_objects before the
/// visibility check). Returns false when some object ran out of position retries.
bool place_objects(const SplitSpec& split, int n, const SamplingOptions& opt,
                   const Directions& dirs, Rng& rng, std::vector<SampledObject>* out) {
  out->clear();
  const Vec3 left(dirs.left), behind(dirs.behind);
  for (int i = 0; i < n; ++i) {
    SampledObject obj;
    obj.size = split.sizes[rng.below(static_cast<int>(split.sizes.size()))];
    obj.radius = obj.size == "large" ? kLargeRadius : kSmallRadius;
    int tries = 0;
    double x = 0, y = 0;
    for (;;) {
      if (++tries > opt.max_retries) return false;
      x = rng.uniform(-3.0, 3.0);
      y = rng.uniform(-3.0, 3.0);
      bool ok = true;
      for (const auto& other : *out) {
        const double dx = x - other.position[0], dy = y - other.position[1];
        if (std::sqrt(dx * dx + dy * dy) - obj.radius - other.radius < opt.min_dist) {
          ok = false;
          break;
        }
        // CLEVR tests all four directions for 0 < margin projection < margin; as they come
        // in +- pairs this is |projection| < margin on both axes (exact 0 slips through, as
        // in CLEVR).
        const Vec3 delta(dx, dy, 0);
        const double along_left = dot(delta, left), along_behind = dot(delta, behind);
        if ((along_left > 0 && along_left < opt.margin) ||
            (-along_left > 0 && -along_left < opt.margin) ||
            (along_behind > 0 && along_behind < opt.margin) ||
            (-along_behind > 0 && -along_behind < opt.margin)) {
          ok = false;
          break;
        }
      }
      if (ok) break;
    }
    obj.shape = split.shapes[rng.below(static_cast<int>(split.shapes.size()))];
    obj.color = split.colors[rng.below(static_cast<int>(split.colors.size()))];
    obj.srgb = find_color(obj.color)->srgb;
    obj.rotation = 360.0 * rng.uniform();
    obj.material = split.materials[rng.below(static_cast<int>(split.materials.size()))];
    obj.position = {x, y, obj.radius};
    out->push_back(obj);
  }
  return true;
}

}  // namespace

SampledScene sample_scene(const SplitSpec& split, Rng& rng, const SamplingOptions& opt) {
  if (split.shapes.empty() || split.colors.empty() || split.materials.empty() ||
      split.sizes.empty())
    throw std::invalid_argument("split '" + split.name + "' has an empty vocabulary");
  for (const auto& c : split.colors)
    if (!find_color(c)) throw std::invalid_argument("unknown colour '" + c + "'");
  if (opt.min_objects < 1 || opt.max_objects < opt.min_objects)
    throw std::invalid_argument("bad object-count range");

  SampledScene scene;
  // Camera first, then the lamps in CLEVR's order (key, back, fill).
  for (int k = 0; k < 3; ++k)
    scene.camera_center[k] = kBaseCameraCenter[k] + jitter(rng, opt.camera_jitter);
  scene.lamp_positions = base_lamp_positions();
  for (auto& lamp : scene.lamp_positions)
    for (int k = 0; k < 3; ++k) lamp[k] += jitter(rng, opt.lamp_jitter);

  const int n = opt.min_objects + rng.below(opt.max_objects - opt.min_objects + 1);
  const Directions dirs = base_directions();
  scene.placements = 0;
  for (;;) {
    if (++scene.placements > opt.max_placements)
      throw std::runtime_error("sample_scene: no valid placement after " +
                               std::to_string(opt.max_placements) + " tries");
    if (!place_objects(split, n, opt, dirs, rng, &scene.objects)) continue;
    if (opt.min_pixels <= 0) break;
    const std::vector<int> counts = visible_pixel_counts(scene, opt.check_width, opt.check_height);
    if (*std::min_element(counts.begin(), counts.end()) >= opt.min_pixels) break;
  }
  return scene;
}

}  // namespace curio::render
