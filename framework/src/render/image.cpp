// SPDX-License-Identifier: MIT
// render/image.cpp: the per-pixel loop (supersampling, threads) and the id-buffer.

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <curio/util/parallel.hpp>

#include "render/lighting.hpp"
#include "render/raycaster.hpp"

namespace curio::render {

namespace {

constexpr int kMaxSupersample = 8;

/// Runs row(y) for every y in [0, height) on `threads` threads (0: one per core); each row
/// writes only its own pixels, so the image is the same for every thread count.
template <class RowFn>
void for_rows(int height, int threads, RowFn row) {
  parallel_for(height, threads, [&](int y, int) { row(y); });
}

Vec3 primary_dir(const Camera& cam, double u, double v) {
  const Vec3 r(cam.right), d(cam.down), f(cam.forward);
  return normalize(r * ((u - cam.cx) / cam.focal) + d * ((v - cam.cy) / cam.focal) + f);
}

uint32_t pixel_hash(int x, int y) {
  uint32_t h = static_cast<uint32_t>(x) * 0x8da6b343U ^ static_cast<uint32_t>(y) * 0xd8163841U;
  h ^= h >> 13;
  h *= 0x5bd1e995U;
  h ^= h >> 15;
  return h;
}

/// Where the ray through (u, v) meets the ground; false when it does not.
bool ground_point(const Camera& cam, double u, double v, Vec3* p) {
  const Vec3 dir = primary_dir(cam, u, v);
  if (dir.z >= 0) return false;
  const Vec3 eye(cam.center);
  *p = eye + dir * (-eye.z / dir.z);
  return true;
}

/// What one pixel's square covers: the objects whose screen boxes meet it and, when the
/// whole square sees the ground plane, the objects that can shadow each lamp there.
struct PixelCover {
  ObjectMask screen = 0;
  bool ground_footprint = false;
  ObjectMask lamps[kNumLamps] = {};

  /// Only unshadowed bare ground: shading varies slowly across the pixel.
  bool smooth() const {
    if (screen != 0 || !ground_footprint) return false;
    for (ObjectMask m : lamps)
      if (m != 0) return false;
    return true;
  }
};

/// The ground footprint of the image rectangle [u0, u1] x [v0, v1]: the centre's ground
/// point and the largest distance of a corner's from it (false if some ray misses the ground).
bool ground_footprint(const Camera& cam, double u0, double v0, double u1, double v1, Vec3* center,
                      double* slack) {
  if (!ground_point(cam, 0.5 * (u0 + u1), 0.5 * (v0 + v1), center)) return false;
  *slack = 0;
  for (int corner = 0; corner < 4; ++corner) {
    Vec3 p;
    if (!ground_point(cam, (corner & 1) ? u1 : u0, (corner & 2) ? v1 : v0, &p)) return false;
    *slack = std::max(*slack, length(p - *center));
  }
  return true;
}

/// Lamp candidates for a strip of pixels, a superset for each pixel's (nullptr: unknown).
struct StripCover {
  bool valid = false;
  ObjectMask lamps[kNumLamps] = {};
  ObjectMask ambient = kAllObjects;
};

StripCover cover_strip(const Camera& cam, const RayCaster& caster, const LightRig& rig,
                       const std::vector<SurfaceInfo>& surf, int x0, int x1, int y) {
  StripCover c;
  Vec3 center;
  double slack;
  if (!ground_footprint(cam, x0, y, x1, y + 1.0, &center, &slack)) return c;
  ground_lamp_candidates(caster, rig, center, slack, nullptr, c.lamps);
  c.ambient = ambient_candidates(surf, center, slack);
  c.valid = true;
  return c;
}

PixelCover cover_pixel(const Camera& cam, const RayCaster& caster, const LightRig& rig,
                       const StripCover& strip, int x, int y) {
  PixelCover c;
  c.screen = caster.screen_candidates(x, y, x + 1.0, y + 1.0);
  Vec3 center;
  double slack;
  if (!ground_footprint(cam, x, y, x + 1.0, y + 1.0, &center, &slack)) return c;
  // Every ground point the pixel's samples can hit lies within `slack` of the centre's.
  ground_lamp_candidates(caster, rig, center, slack, strip.valid ? strip.lamps : nullptr, c.lamps);
  c.ground_footprint = true;
  return c;
}

uint8_t to_byte(double linear) { return linear_to_srgb8(linear); }

constexpr int kStrip = 8;  // pixels per row strip sharing a superset of lamp candidates

}  // namespace

cv::Mat render_scene(const SampledScene& scene, const RenderOptions& opt) {
  if (opt.width <= 0 || opt.height <= 0) throw std::invalid_argument("bad image size");
  const int ss = std::clamp(opt.supersample, 1, kMaxSupersample);
  const int shadow_rays = std::max(1, opt.shadow_samples);
  const Camera cam = scene_camera(scene, opt.width, opt.height);
  RayCaster caster(scene);
  caster.set_screen_boxes(cam);
  const LightRig rig = make_light_rig(scene);
  register_lamps(rig, &caster);
  const std::vector<SurfaceInfo> surf = make_surfaces(scene);
  const Vec3 eye(cam.center);

  cv::Mat image(opt.height, opt.width, CV_8UC3);
  for_rows(opt.height, opt.threads, [&](int y) {
    auto* out = image.ptr<cv::Vec3b>(y);
    Hit hits[kMaxSupersample * kMaxSupersample];
    Vec3 dirs[kMaxSupersample * kMaxSupersample];
    StripCover strip;
    for (int x = 0; x < opt.width; ++x) {
      if (x % kStrip == 0)
        strip = cover_strip(cam, caster, rig, surf, x, std::min(x + kStrip, opt.width), y);
      SampleSlot slot;
      slot.pixel_hash = pixel_hash(x, y);
      slot.shadow_rays = shadow_rays;
      Vec3 sum;
      const PixelCover cover = cover_pixel(cam, caster, rig, strip, x, y);
      if (cover.ground_footprint) {
        slot.ground_candidates = cover.lamps;
        slot.ground_ao = strip.ambient;  // the strip holds the pixel, so a superset
      }
      if (ss > 1 && cover.smooth()) {
        // Bare, unshadowed ground varies slowly: one sample is as good as ss x ss.
        const Vec3 dir = primary_dir(cam, x + 0.5, y + 0.5);
        Hit hit;
        caster.nearest(eye, dir, 0.0, 1e9, 0, -1, &hit);
        slot.count = 1;
        sum = shade(caster, rig, surf, hit, dir, slot, 0);
      } else {
        // Primary hits first: when all ss x ss land on the same matte surface, one shading
        // call at the pixel centre with all the pixel's shadow rays gives the same average
        // for a quarter of the work. Edges and metal (whose mirror images have edges of
        // their own) get every sample shaded.
        const int n = ss * ss;
        bool uniform = true;
        for (int k = 0; k < n; ++k) {
          const double u = x + (k % ss + 0.5) / ss, v = y + (k / ss + 0.5) / ss;
          dirs[k] = primary_dir(cam, u, v);
          // The pixel's mask is a superset of the sample's: the same nearest hit.
          caster.nearest(eye, dirs[k], 0.0, 1e9, cover.screen, -1, &hits[k]);
          if (hits[k].object != hits[0].object) uniform = false;
        }
        if (uniform && hits[0].object >= 0 && surf[hits[0].object].material == Material::metal)
          uniform = false;
        Hit center = hits[0];
        Vec3 center_dir = dirs[0];
        if (uniform && n > 1) {
          center_dir = primary_dir(cam, x + 0.5, y + 0.5);
          caster.nearest(eye, center_dir, 0.0, 1e9, cover.screen, -1, &center);
          uniform = center.object == hits[0].object;
        }
        if (uniform) {
          slot.count = 1;
          slot.shadow_rays = shadow_rays * n;
          sum = shade(caster, rig, surf, center, center_dir, slot, 0);
        } else {
          slot.count = n;
          for (int k = 0; k < n; ++k) {
            slot.index = k;
            sum += shade(caster, rig, surf, hits[k], dirs[k], slot, 0);
          }
          sum *= 1.0 / n;
        }
      }
      out[x] = cv::Vec3b(to_byte(sum.z), to_byte(sum.y), to_byte(sum.x));  // BGR
    }
  });
  return image;
}

cv::Mat render_id_buffer(const SampledScene& scene, int width, int height) {
  const Camera cam = scene_camera(scene, width, height);
  RayCaster caster(scene);
  caster.set_screen_boxes(cam);
  const Vec3 eye(cam.center);
  cv::Mat ids(height, width, CV_32S);
  for (int y = 0; y < height; ++y) {
    auto* row = ids.ptr<int32_t>(y);
    for (int x = 0; x < width; ++x) {
      const double u = x + 0.5, v = y + 0.5;
      Hit hit;
      caster.nearest(eye, primary_dir(cam, u, v), 0.0, 1e9, caster.screen_candidates(u, v), -1,
                     &hit);
      row[x] = hit.object >= 0 ? hit.object : -1;
    }
  }
  return ids;
}

std::vector<int> visible_pixel_counts(const SampledScene& scene, int width, int height) {
  const cv::Mat ids = render_id_buffer(scene, width, height);
  std::vector<int> counts(scene.objects.size(), 0);
  for (int y = 0; y < height; ++y) {
    const auto* row = ids.ptr<int32_t>(y);
    for (int x = 0; x < width; ++x)
      if (row[x] >= 0) ++counts[row[x]];
  }
  return counts;
}

}  // namespace curio::render
