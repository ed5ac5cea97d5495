// SPDX-License-Identifier: MIT
// render/raycaster.hpp: nearest-hit and shadow queries over one scene's objects and ground.
#pragma once

#include <cstdint>
#include <curio/render/render.hpp>
#include <vector>

#include "render/primitives.hpp"
#include "render/vec3.hpp"

namespace curio::render {

inline constexpr int kGround = -1;  ///< Hit::object of the ground plane z = 0
inline constexpr int kNoHit = -2;   ///< Hit::object of a ray that leaves the scene

struct Hit {
  int object = kNoHit;
  double t = 0;
  Vec3 point;
  Vec3 normal;  ///< facing the ray
};

/// A set of object indices as bits (a scene has at most 64 objects).
using ObjectMask = uint64_t;
inline constexpr ObjectMask kAllObjects = ~ObjectMask{0};

class RayCaster {
 public:
  explicit RayCaster(const SampledScene& scene);

  const std::vector<Primitive>& primitives() const { return prims_; }
  int size() const { return static_cast<int>(prims_.size()); }

  /// Nearest hit along o + t d (d unit), t in (tmin, tmax), among the objects in `mask`
  /// (minus `skip`) and the ground. Returns false (hit->object = kNoHit) when none.
  bool nearest(const Vec3& o, const Vec3& d, double tmin, double tmax, ObjectMask mask, int skip,
               Hit* hit) const;

  /// True when an object in `mask` (minus `skip`) blocks o + t d for t in (tmin, tmax).
  bool occluded(const Vec3& o, const Vec3& d, double tmin, double tmax, ObjectMask mask,
                int skip) const;

  /// The objects in `within` whose bounding sphere comes near the segment a-b, within a
  /// tolerance that grows linearly from `slack_a` at a to `slack_b` at b: the only ones that
  /// can block a ray from a point within slack_a of a to a point within slack_b of b.
  ObjectMask near_segment(const Vec3& a, const Vec3& b, double slack_b, double slack_a = 0.0,
                          ObjectMask within = kAllObjects) const;

  /// Registers a point (a lamp) that shadow rays run to, with the lamp's `slack` (its
  /// radius); returns its index for the two queries below, which give the same masks as
  /// near_segment but rule most objects out first with precomputed bounds.
  int add_target(const Vec3& target, double slack);
  int target_count() const { return static_cast<int>(targets_.size()); }
  /// near_segment(a, target, slack + extra, extra, within) for a point a on (just above)
  /// the ground.
  ObjectMask near_ground_segment(int target, const Vec3& a, double extra,
                                 ObjectMask within = kAllObjects) const;
  /// near_segment(a, target, slack, 0, within) for a point a on object `object`.
  ObjectMask near_object_segment(int target, int object, const Vec3& a,
                                 ObjectMask within = kAllObjects) const;

  /// Image boxes (pixel-edge coordinates, slightly grown) of every object under `camera`,
  /// for culling primary rays.
  void set_screen_boxes(const Camera& camera);
  /// The objects whose screen box contains the image point (u, v).
  ObjectMask screen_candidates(double u, double v) const;
  /// The objects whose screen box meets the square [u0, u1] x [v0, v1].
  ObjectMask screen_candidates(double u0, double v0, double u1, double v1) const;

 private:
  std::vector<SampledObject> objects_;
  std::vector<Primitive> prims_;
  std::vector<Box> screen_boxes_;

  struct GroundBox {
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    double grow = 1;  ///< how much an extra slack widens the box
    bool always = false, never = false;
  };
  struct Target {
    Vec3 target;
    double slack = 0;
    std::vector<GroundBox> ground_boxes;  ///< per object: where ground rays can pass it
    std::vector<ObjectMask> from_object;  ///< per object: who can block rays leaving it
  };
  std::vector<Target> targets_;
};

}  // namespace curio::render
