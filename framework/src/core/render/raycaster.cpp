// SPDX-License-Identifier: MIT
// render/raycaster.cpp: scene queries with bounding-sphere and screen-box culling.

#include "core/render/raycaster.hpp"

#include <algorithm>
#include <stdexcept>

namespace curio::render {

RayCaster::RayCaster(const SampledScene& scene) {
  if (scene.objects.size() > 64) throw std::invalid_argument("a scene has at most 64 objects");
  objects_ = scene.objects;
  prims_.reserve(scene.objects.size());
  for (const auto& obj : scene.objects) prims_.push_back(make_primitive(obj));
}

bool RayCaster::nearest(const Vec3& o, const Vec3& d, double tmin, double tmax,
                        ObjectMask mask, int skip, Hit* hit) const {
  hit->object = kNoHit;
  double best = tmax;
  Vec3 best_n;
  // The ground first: it bounds every later object test.
  if (d.z < 0 && o.z > 0) {
    const double t = -o.z / d.z;
    if (t > tmin && t < best) {
      best = t;
      hit->object = kGround;
      best_n = Vec3(0, 0, 1);
    }
  }
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (!((mask >> i) & 1) || i == skip) continue;
    const Primitive& p = prims_[i];
    if (!hits_bound(p, o, d, best)) continue;
    double t;
    Vec3 normal;
    if (intersect(p, o, d, tmin, best, &t, &normal)) {
      best = t;
      best_n = normal;
      hit->object = i;
    }
  }
  if (hit->object == kNoHit) return false;
  hit->t = best;
  hit->point = o + d * best;
  hit->normal = best_n;
  return true;
}

bool RayCaster::occluded(const Vec3& o, const Vec3& d, double tmin, double tmax,
                         ObjectMask mask, int skip) const {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (!((mask >> i) & 1) || i == skip) continue;
    const Primitive& p = prims_[i];
    if (!hits_bound(p, o, d, tmax)) continue;
    double t;
    Vec3 normal;
    if (intersect(p, o, d, tmin, tmax, &t, &normal)) return true;
  }
  return false;
}

ObjectMask RayCaster::near_segment(const Vec3& a, const Vec3& b, double slack_b,
                                   double slack_a) const {
  ObjectMask mask = 0;
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  const int n = size();
  for (int i = 0; i < n; ++i) {
    const Primitive& p = prims_[i];
    const Vec3 ac = p.bound_center - a;
    const double s = len2 > 0 ? std::clamp(dot(ac, ab) / len2, 0.0, 1.0) : 0.0;
    const Vec3 off = ac - ab * s;
    const double reach = p.bound_radius + slack_a + (slack_b - slack_a) * s;
    if (dot(off, off) < reach * reach) mask |= ObjectMask{1} << i;
  }
  return mask;
}

void RayCaster::set_screen_boxes(const Camera& camera) {
  screen_boxes_.clear();
  for (const auto& obj : objects_) {
    Box b = project_box(obj, camera, BoxModel::rendered);
    // One pixel of slack covers sphere-tracing tolerance and rounding at the silhouette.
    b.x1 -= 1;
    b.y1 -= 1;
    b.x2 += 1;
    b.y2 += 1;
    screen_boxes_.push_back(b);
  }
}

ObjectMask RayCaster::screen_candidates(double u, double v) const {
  if (screen_boxes_.empty()) return kAllObjects;
  ObjectMask mask = 0;
  for (size_t i = 0; i < screen_boxes_.size(); ++i) {
    const Box& b = screen_boxes_[i];
    if (u >= b.x1 && u <= b.x2 && v >= b.y1 && v <= b.y2) mask |= ObjectMask{1} << i;
  }
  return mask;
}

ObjectMask RayCaster::screen_candidates(double u0, double v0, double u1, double v1) const {
  if (screen_boxes_.empty()) return kAllObjects;
  ObjectMask mask = 0;
  for (size_t i = 0; i < screen_boxes_.size(); ++i) {
    const Box& b = screen_boxes_[i];
    if (u1 >= b.x1 && u0 <= b.x2 && v1 >= b.y1 && v0 <= b.y2) mask |= ObjectMask{1} << i;
  }
  return mask;
}

}  // namespace curio::render
