// SPDX-License-Identifier: MIT
// render/primitives.cpp: ray tests of the unit shapes, in the object's own frame.
//
// Flat faces are hit analytically; only rays whose hit lands on a rounded edge are refined
// by sphere tracing the exact signed distance of the rounded solid, starting at the entry
// of the sharp solid that encloses it (so tracing starts close and takes a few steps).

#include "render/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace curio::render {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTraceEps = 1e-4;  // sphere-tracing convergence, in units of r (0.002 px)
constexpr int kTraceSteps = 80;

struct LocalHit {
  double t = kInf;
  Vec3 n;
};

double sign_of(double v) { return v < 0 ? -1.0 : 1.0; }

// ---- sphere ---------------------------------------------------------------------------------

bool hit_sphere(const Vec3& o, const Vec3& d, double radius, double tmin, double tmax,
                LocalHit* hit) {
  const double b = dot(o, d);
  const double c = dot(o, o) - radius * radius;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  double t = -b - s;
  if (t <= tmin) t = -b + s;
  if (t <= tmin || t >= tmax) return false;
  hit->t = t;
  hit->n = (o + d * t) / radius;
  return true;
}

// ---- rounded box ----------------------------------------------------------------------------

double rounded_box_sdf(const Vec3& p, const Vec3& inner, double bevel) {
  const double qx = std::abs(p.x) - inner.x, qy = std::abs(p.y) - inner.y,
               qz = std::abs(p.z) - inner.z;
  const Vec3 outside(std::max(qx, 0.0), std::max(qy, 0.0), std::max(qz, 0.0));
  return length(outside) + std::min(std::max(qx, std::max(qy, qz)), 0.0) - bevel;
}

Vec3 rounded_box_normal(const Vec3& p, const Vec3& inner) {
  const double qx = std::abs(p.x) - inner.x, qy = std::abs(p.y) - inner.y,
               qz = std::abs(p.z) - inner.z;
  Vec3 n(sign_of(p.x) * std::max(qx, 0.0), sign_of(p.y) * std::max(qy, 0.0),
         sign_of(p.z) * std::max(qz, 0.0));
  const double len = length(n);
  if (len > 1e-12) return n / len;
  // Inside the inner box (only on a degenerate trace): the nearest face's normal.
  if (qx >= qy && qx >= qz) return {sign_of(p.x), 0, 0};
  if (qy >= qz) return {0, sign_of(p.y), 0};
  return {0, 0, sign_of(p.z)};
}

bool hit_rounded_box(const Vec3& o, const Vec3& d, const Vec3& half, double bevel, double tmin,
                     double tmax, LocalHit* hit) {
  const double h[3] = {half.x, half.y, half.z};
  const double oo[3] = {o.x, o.y, o.z};
  const double dd[3] = {d.x, d.y, d.z};
  double t0 = -kInf, t1 = kInf;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dd[i]) < 1e-14) {
      if (std::abs(oo[i]) > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / dd[i];
    double ta = (-h[i] - oo[i]) * inv, tb = (h[i] - oo[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      axis = i;
    }
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t1 <= tmin || t0 >= tmax) return false;
  const Vec3 inner(half.x - bevel, half.y - bevel, half.z - bevel);
  double t = std::max(t0, tmin);
  if (t0 > tmin && axis >= 0) {
    const Vec3 p = o + d * t0;
    const double pp[3] = {p.x, p.y, p.z};
    bool flat = true;
    for (int i = 0; i < 3; ++i)
      if (i != axis && std::abs(pp[i]) > h[i] - bevel) flat = false;
    if (flat) {
      Vec3 n;
      (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = sign_of(pp[axis]);
      hit->t = t0;
      hit->n = n;
      return true;
    }
  }
  const double tend = std::min(t1, tmax);
  for (int step = 0; step < kTraceSteps; ++step) {
    const Vec3 p = o + d * t;
    const double dist = rounded_box_sdf(p, inner, bevel);
    if (dist < kTraceEps) {
      if (t <= tmin) return false;
      hit->t = t;
      hit->n = rounded_box_normal(p, inner);
      return true;
    }
    t += dist;
    if (t >= tend) return false;
  }
  return false;  // a grazing ray that never came within kTraceEps: counts as a miss
}

// ---- rounded cylinder -----------------------------------------------------------------------

double rounded_cylinder_sdf(const Vec3& p, double bevel) {
  const double qx = std::sqrt(p.x * p.x + p.y * p.y) - (1.0 - bevel);
  const double qz = std::abs(p.z) - (1.0 - bevel);
  const double ox = std::max(qx, 0.0), oz = std::max(qz, 0.0);
  return std::sqrt(ox * ox + oz * oz) + std::min(std::max(qx, qz), 0.0) - bevel;
}

Vec3 rounded_cylinder_normal(const Vec3& p, double bevel) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  const double qx = rho - (1.0 - bevel);
  const double qz = std::abs(p.z) - (1.0 - bevel);
  const double ux = rho > 1e-12 ? p.x / rho : 1.0, uy = rho > 1e-12 ? p.y / rho : 0.0;
  if (qx > 0 && qz > 0) return normalize(Vec3(qx * ux, qx * uy, qz * sign_of(p.z)));
  if (qx > qz) return {ux, uy, 0};
  return {0, 0, sign_of(p.z)};
}

bool hit_rounded_cylinder(const Vec3& o, const Vec3& d, double bevel, double tmin, double tmax,
                          LocalHit* hit) {
  // The sharp cylinder's interval first: side (infinite tube) meets the z slab.
  double ts0 = -kInf, ts1 = kInf;
  const double a = d.x * d.x + d.y * d.y;
  if (a < 1e-14) {
    if (o.x * o.x + o.y * o.y > 1.0) return false;
  } else {
    const double b = o.x * d.x + o.y * d.y;
    const double c = o.x * o.x + o.y * o.y - 1.0;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double s = std::sqrt(disc);
    ts0 = (-b - s) / a;
    ts1 = (-b + s) / a;
  }
  double tz0 = -kInf, tz1 = kInf;
  if (std::abs(d.z) < 1e-14) {
    if (std::abs(o.z) > 1.0) return false;
  } else {
    tz0 = (-1.0 - o.z) / d.z;
    tz1 = (1.0 - o.z) / d.z;
    if (tz0 > tz1) std::swap(tz0, tz1);
  }
  const bool side_entry = ts0 > tz0;
  const double t0 = std::max(ts0, tz0), t1 = std::min(ts1, tz1);
  if (t0 > t1 || t1 <= tmin || t0 >= tmax) return false;
  double t = std::max(t0, tmin);
  if (t0 > tmin) {
    const Vec3 p = o + d * t0;
    if (side_entry && std::abs(p.z) <= 1.0 - bevel) {
      hit->t = t0;
      hit->n = normalize(Vec3(p.x, p.y, 0));
      return true;
    }
    if (!side_entry && p.x * p.x + p.y * p.y <= (1.0 - bevel) * (1.0 - bevel)) {
      hit->t = t0;
      hit->n = {0, 0, sign_of(p.z)};
      return true;
    }
  }
  const double tend = std::min(t1, tmax);
  for (int step = 0; step < kTraceSteps; ++step) {
    const Vec3 p = o + d * t;
    const double dist = rounded_cylinder_sdf(p, bevel);
    if (dist < kTraceEps) {
      if (t <= tmin) return false;
      hit->t = t;
      hit->n = rounded_cylinder_normal(p, bevel);
      return true;
    }
    t += dist;
    if (t >= tend) return false;
  }
  return false;
}

// ---- cone -----------------------------------------------------------------------------------

bool hit_cone(const Vec3& o, const Vec3& d, double tmin, double tmax, LocalHit* hit) {
  // Lateral surface x^2 + y^2 = k (1 - z)^2 with k = 1/4 (radius 1 at z = -1, apex at z = 1).
  constexpr double k = 0.25;
  const double w = 1.0 - o.z;
  const double qa = d.x * d.x + d.y * d.y - k * d.z * d.z;
  const double qb = 2.0 * (o.x * d.x + o.y * d.y + k * w * d.z);
  const double qc = o.x * o.x + o.y * o.y - k * w * w;
  double best = tmax;
  Vec3 best_n;
  auto try_lateral = [&](double t) {
    if (!(t > tmin && t < best)) return;
    const Vec3 p = o + d * t;
    if (p.z < -1.0 || p.z > 1.0) return;
    best = t;
    best_n = Vec3(p.x, p.y, k * (1.0 - p.z));
  };
  if (std::abs(qa) < 1e-14) {
    if (std::abs(qb) > 1e-14) try_lateral(-qc / qb);
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      try_lateral((-qb - s) / (2.0 * qa));
      try_lateral((-qb + s) / (2.0 * qa));
    }
  }
  if (std::abs(d.z) > 1e-14) {  // the base disk
    const double t = (-1.0 - o.z) / d.z;
    if (t > tmin && t < best) {
      const Vec3 p = o + d * t;
      if (p.x * p.x + p.y * p.y <= 1.0) {
        best = t;
        best_n = Vec3(0, 0, -1);
      }
    }
  }
  if (best >= tmax) return false;
  hit->t = best;
  hit->n = normalize(best_n);
  return true;
}

// ---- bowl -----------------------------------------------------------------------------------

bool hit_bowl(const Vec3& o, const Vec3& d, double tmin, double tmax, LocalHit* hit) {
  // A solid shell between the spheres of radius 1 and kBowlInner, below z = 0. Its surface
  // is the outer and inner lower hemispheres and the rim annulus; the first crossing of any
  // of them (within its valid part) is the first hit of the solid.
  double best = tmax;
  Vec3 best_n;
  auto sphere_roots = [&](double radius, bool inner) {
    const double b = dot(o, d);
    const double c = dot(o, o) - radius * radius;
    const double disc = b * b - c;
    if (disc < 0) return;
    const double s = std::sqrt(disc);
    for (double t : {-b - s, -b + s}) {
      if (!(t > tmin && t < best)) continue;
      const Vec3 p = o + d * t;
      if (p.z > 0) continue;
      best = t;
      best_n = inner ? -p / radius : p / radius;
    }
  };
  sphere_roots(1.0, false);
  sphere_roots(kBowlInner, true);
  if (std::abs(d.z) > 1e-14) {
    const double t = -o.z / d.z;
    if (t > tmin && t < best) {
      const Vec3 p = o + d * t;
      const double rho2 = p.x * p.x + p.y * p.y;
      if (rho2 <= 1.0 && rho2 >= kBowlInner * kBowlInner) {
        best = t;
        best_n = Vec3(0, 0, 1);
      }
    }
  }
  if (best >= tmax) return false;
  hit->t = best;
  hit->n = best_n;
  return true;
}

}  // namespace

Vec3 box_half_extents(Shape shape) {
  if (shape == Shape::cuboid) return {kCuboidHalfX, kCuboidHalfY, 1.0};
  return {1.0, 1.0, 1.0};
}

Primitive make_primitive(const SampledObject& object) {
  Primitive prim;
  prim.shape = object.shape;
  prim.center = Vec3(object.position);
  prim.radius = object.radius;
  prim.inv_radius = 1.0 / object.radius;
  prim.cos_yaw = std::cos(object.rotation);  // radians, as CLEVR v1.0 drew it
  prim.sin_yaw = std::sin(object.rotation);
  prim.convex = object.shape != Shape::bowl;
  prim.bound_center = prim.center;
  double local_bound = 1.0;
  switch (object.shape) {
    case Shape::sphere:
    case Shape::bowl: local_bound = 1.0; break;
    case Shape::cube:
    case Shape::cuboid: {
      const Vec3 h = box_half_extents(object.shape);
      const Vec3 inner(h.x - kBoxBevel, h.y - kBoxBevel, h.z - kBoxBevel);
      local_bound = length(inner) + kBoxBevel;
      break;
    }
    case Shape::cylinder: {
      const double inner = 1.0 - kCylinderBevel;
      local_bound = std::sqrt(2.0) * inner + kCylinderBevel;
      break;
    }
    case Shape::cone: local_bound = std::sqrt(2.0); break;
  }
  prim.bound_radius = local_bound * object.radius * (1.0 + 1e-9);
  return prim;
}

bool intersect(const Primitive& prim, const Vec3& o, const Vec3& d, double tmin, double tmax,
               double* t, Vec3* normal) {
  const Vec3 lo = prim.to_local_point(o);
  const Vec3 ld = prim.to_local_dir(d);
  const double ltmin = tmin * prim.inv_radius, ltmax = tmax * prim.inv_radius;
  LocalHit hit;
  bool found = false;
  switch (prim.shape) {
    case Shape::sphere: found = hit_sphere(lo, ld, 1.0, ltmin, ltmax, &hit); break;
    case Shape::cube:
    case Shape::cuboid:
      found = hit_rounded_box(lo, ld, box_half_extents(prim.shape), kBoxBevel, ltmin, ltmax, &hit);
      break;
    case Shape::cylinder:
      found = hit_rounded_cylinder(lo, ld, kCylinderBevel, ltmin, ltmax, &hit);
      break;
    case Shape::cone: found = hit_cone(lo, ld, ltmin, ltmax, &hit); break;
    case Shape::bowl: found = hit_bowl(lo, ld, ltmin, ltmax, &hit); break;
  }
  if (!found) return false;
  *t = hit.t * prim.radius;
  Vec3 n = prim.to_world_dir(hit.n);
  if (dot(n, d) > 0) n = -n;
  *normal = n;
  return true;
}

}  // namespace curio::render
