// SPDX-License-Identifier: MIT
// render/primitives.hpp: the six analytic shapes, placed in the world, and their ray tests.
#pragma once

#include <curio/render/render.hpp>

#include "render/vec3.hpp"

namespace curio::render {

// Shape dimensions in units of the object's radius r, in the object's frame (origin at the
// CLEVR centre (x, y, r), z up, the ground at z = -1).
/// Edge rounding of cubes and cuboids (CLEVR's SmoothCube has visibly bevelled edges; the
/// fact sheet's box study puts the silhouette a little inside the sharp corners).
inline constexpr double kBoxBevel = 0.12;
/// Cuboid half-extents: a cube stretched along its own x axis and thinned along y, so its
/// footprint is 2:1 but its height equals the cube's.
inline constexpr double kCuboidHalfX = 1.4;
inline constexpr double kCuboidHalfY = 0.7;
/// Cylinder: radius 1, z in [-1, 1], rims rounded like CLEVR's SmoothCylinder.
inline constexpr double kCylinderBevel = 0.07;
/// Bowl: the lower half of a spherical shell, outer radius 1, inner radius kBowlInner,
/// open at the top (the rim is the annulus at z = 0).
inline constexpr double kBowlInner = 0.86;
// Cone: base radius 1 at z = -1, apex at z = +1.

/// Half-extents of the (rounded) box shapes.
Vec3 box_half_extents(Shape shape);

/// An object placed in the world, with what the ray tests need precomputed.
struct Primitive {
  Shape shape = Shape::sphere;
  Vec3 center;          ///< world centre (x, y, r)
  double radius = 1.0;  ///< r
  double inv_radius = 1.0;
  double cos_yaw = 1.0, sin_yaw = 0.0;
  Vec3 bound_center;  ///< bounding sphere, world units
  double bound_radius = 1.0;
  bool convex = true;  ///< convex shapes never shadow or reflect onto themselves

  Vec3 to_local_point(const Vec3& p) const {
    const Vec3 q = (p - center) * inv_radius;
    return {cos_yaw * q.x + sin_yaw * q.y, -sin_yaw * q.x + cos_yaw * q.y, q.z};
  }
  Vec3 to_local_dir(const Vec3& d) const {
    return {cos_yaw * d.x + sin_yaw * d.y, -sin_yaw * d.x + cos_yaw * d.y, d.z};
  }
  Vec3 to_world_dir(const Vec3& d) const {
    return {cos_yaw * d.x - sin_yaw * d.y, sin_yaw * d.x + cos_yaw * d.y, d.z};
  }
};

Primitive make_primitive(const SampledObject& object);

/// True when the ray o + t d (d unit) can meet the primitive's bounding sphere for t < tmax.
inline bool hits_bound(const Primitive& prim, const Vec3& o, const Vec3& d, double tmax) {
  const Vec3 oc = prim.bound_center - o;
  const double along = dot(oc, d);
  const double r2 = prim.bound_radius * prim.bound_radius;
  const double c2 = dot(oc, oc);
  if (along < 0 && c2 > r2) return false;  // behind the origin and the origin is outside
  const double perp2 = c2 - along * along;
  if (perp2 > r2) return false;
  return along - std::sqrt(r2 - perp2) < tmax;
}

/// Nearest surface hit with t in (tmin, tmax) of the world ray o + t d (d unit). On a hit,
/// *t is the world distance and *normal the world normal, turned to face the ray.
bool intersect(const Primitive& prim, const Vec3& o, const Vec3& d, double tmin, double tmax,
               double* t, Vec3* normal);

}  // namespace curio::render
