// SPDX-License-Identifier: MIT
// render/raycaster.cpp: scene queries with bounding-sphere and screen-box culling.

#include "render/raycaster.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace curio::render {

RayCaster::RayCaster(const SampledScene& scene) {
  if (scene.objects.size() > 64) throw std::invalid_argument("a scene has at most 64 objects");
  objects_ = scene.objects;
  prims_.reserve(scene.objects.size());
  for (const auto& obj : scene.objects) prims_.push_back(make_primitive(obj));
}

bool RayCaster::nearest(const Vec3& o, const Vec3& d, double tmin, double tmax, ObjectMask mask,
                        int skip, Hit* hit) const {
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

bool RayCaster::occluded(const Vec3& o, const Vec3& d, double tmin, double tmax, ObjectMask mask,
                         int skip) const {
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

namespace {

/// True when the bounding sphere of `p` comes within the (linearly growing) tolerance of
/// the segment a + s (b - a), s in [0, 1]; inv_len2 = 1 / |b - a|^2 (0 for a point).
inline bool segment_near(const Primitive& p, const Vec3& a, const Vec3& ab, double inv_len2,
                         double slack_a, double slack_b) {
  const Vec3 ac = p.bound_center - a;
  const double s = std::clamp(dot(ac, ab) * inv_len2, 0.0, 1.0);
  const Vec3 off = ac - ab * s;
  const double reach = p.bound_radius + slack_a + (slack_b - slack_a) * s;
  return dot(off, off) < reach * reach;
}

}  // namespace

ObjectMask RayCaster::near_segment(const Vec3& a, const Vec3& b, double slack_b, double slack_a,
                                   ObjectMask within) const {
  ObjectMask mask = 0;
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  const double inv_len2 = len2 > 0 ? 1.0 / len2 : 0.0;
  const int n = size();
  for (int i = 0; i < n; ++i)
    if (((within >> i) & 1) && segment_near(prims_[i], a, ab, inv_len2, slack_a, slack_b))
      mask |= ObjectMask{1} << i;
  return mask;
}

int RayCaster::add_target(const Vec3& target, double slack) {
  Target g;
  g.target = target;
  g.slack = slack;
  // From an object: a ray from a point of object i's bounding sphere to the lamp disk stays
  // within (1 - s) R_i + s slack of the segment from i's centre to the lamp.
  for (const Primitive& p : prims_)
    g.from_object.push_back(near_segment(p.bound_center, target, slack, p.bound_radius));
  // From the ground: a segment from a ground point p to the target T passes within D of a
  // centre c only if, at some height z in [c.z - D, c.z + D], its horizontal position
  // q = p + (T - p) z / T.z is within D of c. Solving for p: a disk of centre
  // (c - T t) / (1 - t) and radius D / (1 - t), t = z / T.z. Both move monotonically with t,
  // so the bounding box of the disks at the two ends of the height range bounds them all.
  for (const Primitive& p : prims_) {
    GroundBox box;
    const double d = p.bound_radius + slack + 1e-3;  // 1e-3: ray origins sit just above z=0
    const double z0 = std::max(0.0, p.bound_center.z - d);
    const double z1 = std::min(target.z, p.bound_center.z + d);
    if (target.z <= 0 || z1 >= target.z * (1.0 - 1e-6)) {
      box.always = true;  // the object reaches the target's height: no useful bound
    } else if (z0 > z1) {
      box.never = true;
    } else {
      box.x0 = box.y0 = std::numeric_limits<double>::infinity();
      box.x1 = box.y1 = -std::numeric_limits<double>::infinity();
      for (double z : {z0, z1}) {
        const double t = z / target.z;
        const double k = 1.0 / (1.0 - t);
        const double cx = (p.bound_center.x - target.x * t) * k;
        const double cy = (p.bound_center.y - target.y * t) * k;
        box.x0 = std::min(box.x0, cx - d * k);
        box.x1 = std::max(box.x1, cx + d * k);
        box.y0 = std::min(box.y0, cy - d * k);
        box.y1 = std::max(box.y1, cy + d * k);
        box.grow = k;  // the larger k (at z1) comes last
      }
    }
    g.ground_boxes.push_back(box);
  }
  targets_.push_back(std::move(g));
  return static_cast<int>(targets_.size()) - 1;
}

ObjectMask RayCaster::near_ground_segment(int target, const Vec3& a, double extra,
                                          ObjectMask within) const {
  const Target& g = targets_[target];
  const Vec3 ab = g.target - a;
  const double len2 = dot(ab, ab);
  const double inv_len2 = len2 > 0 ? 1.0 / len2 : 0.0;
  ObjectMask mask = 0;
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (!((within >> i) & 1)) continue;
    const GroundBox& box = g.ground_boxes[i];
    if (box.never) continue;
    if (!box.always) {
      const double m = extra * box.grow;
      if (a.x < box.x0 - m || a.x > box.x1 + m || a.y < box.y0 - m || a.y > box.y1 + m) continue;
    }
    if (segment_near(prims_[i], a, ab, inv_len2, extra, g.slack + extra))
      mask |= ObjectMask{1} << i;
  }
  return mask;
}

ObjectMask RayCaster::near_object_segment(int target, int object, const Vec3& a,
                                          ObjectMask within) const {
  const Target& g = targets_[target];
  return near_segment(a, g.target, g.slack, 0.0, within & g.from_object[object]);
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
