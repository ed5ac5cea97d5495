// SPDX-License-Identifier: MIT
// render/image.cpp: the per-pixel loop (supersampling, threads) and the id-buffer.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "core/render/lighting.hpp"
#include "core/render/raycaster.hpp"

namespace curio::render {

namespace {

/// Runs row(y) for every y in [0, height) on `threads` threads. Rows are dealt out
/// round-robin; each row writes only its own pixels, so the result is the same for every
/// thread count.
template <class RowFn>
void for_rows(int height, int threads, RowFn row) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, height);
  if (threads <= 1) {
    for (int y = 0; y < height; ++y) row(y);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int y = t; y < height; y += threads) row(y);
    });
  for (auto& th : pool) th.join();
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

/// True when pixel (x, y) sees only ground that no object shadows from any lamp and no
/// object covers: its shading is smooth across the pixel.
bool smooth_ground_pixel(const Camera& cam, const RayCaster& caster, const LightRig& rig, int x,
                         int y) {
  if (caster.screen_candidates(x, y, x + 1.0, y + 1.0) != 0) return false;
  Vec3 center;
  if (!ground_point(cam, x + 0.5, y + 0.5, &center)) return false;
  double slack = 0;
  for (int corner = 0; corner < 4; ++corner) {
    Vec3 p;
    if (!ground_point(cam, x + (corner & 1), y + (corner >> 1), &p)) return false;
    slack = std::max(slack, length(p - center));
  }
  return lamps_clear(caster, rig, center, slack);
}

uint8_t to_byte(double linear) {
  return static_cast<uint8_t>(std::lround(linear_to_srgb(linear) * 255.0));
}

}  // namespace

cv::Mat render_scene(const SampledScene& scene, const RenderOptions& opt) {
  if (opt.width <= 0 || opt.height <= 0) throw std::invalid_argument("bad image size");
  const int ss = std::max(1, opt.supersample);
  const int shadow_rays = std::max(1, opt.shadow_samples);
  const Camera cam = scene_camera(scene, opt.width, opt.height);
  RayCaster caster(scene);
  caster.set_screen_boxes(cam);
  const LightRig rig = make_light_rig(scene);
  const std::vector<SurfaceInfo> surf = make_surfaces(scene);
  const Vec3 eye(cam.center);

  cv::Mat image(opt.height, opt.width, CV_8UC3);
  for_rows(opt.height, opt.threads, [&](int y) {
    auto* out = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < opt.width; ++x) {
      SampleSlot slot;
      slot.pixel_hash = pixel_hash(x, y);
      slot.shadow_rays = shadow_rays;
      Vec3 sum;
      if (ss > 1 && smooth_ground_pixel(cam, caster, rig, x, y)) {
        // Bare, unshadowed ground varies slowly: one sample is as good as ss x ss.
        const Vec3 dir = primary_dir(cam, x + 0.5, y + 0.5);
        Hit hit;
        caster.nearest(eye, dir, 0.0, 1e9, 0, -1, &hit);
        slot.count = 1;
        sum = shade(caster, rig, surf, hit, dir, slot, 0);
      } else {
        slot.count = ss * ss;
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) {
            const double u = x + (sx + 0.5) / ss, v = y + (sy + 0.5) / ss;
            const Vec3 dir = primary_dir(cam, u, v);
            Hit hit;
            caster.nearest(eye, dir, 0.0, 1e9, caster.screen_candidates(u, v), -1, &hit);
            slot.index = sy * ss + sx;
            sum += shade(caster, rig, surf, hit, dir, slot, 0);
          }
        sum *= 1.0 / (ss * ss);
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
