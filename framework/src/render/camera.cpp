// SPDX-License-Identifier: MIT
// render/camera.cpp: CLEVR's look-at-origin pinhole camera, pixel_coords and amodal boxes.

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/primitives.hpp"
#include "render/vec3.hpp"

namespace curio::render {

Point3 Camera::to_camera(const Point3& world) const {
  const Vec3 q = Vec3(world) - Vec3(center);
  return {dot(q, Vec3(right)), dot(q, Vec3(down)), dot(q, Vec3(forward))};
}

Point3 Camera::project(const Point3& world) const {
  const Point3 c = to_camera(world);
  return {focal * c[0] / c[2] + cx, focal * c[1] / c[2] + cy, c[2]};
}

Camera look_at_camera(const Point3& center, int width, int height) {
  Camera cam;
  cam.center = center;
  const Vec3 c(center);
  const Vec3 forward = normalize(-c);
  const Vec3 right = normalize(cross(forward, Vec3(0, 0, 1)));
  const Vec3 up = cross(right, forward);
  cam.forward = forward.point();
  cam.right = right.point();
  cam.down = (-up).point();
  cam.width = width;
  cam.height = height;
  // Blender's 35 mm lens on its 32 mm sensor fitted to the width: f = 35 / 32 * width.
  cam.focal = 525.0 * width / 480.0;
  cam.cx = 0.5 * width;
  cam.cy = 0.5 * height;
  return cam;
}

std::array<double, 3> pixel_coords(const SampledObject& object, const Camera& camera) {
  const Point3 p = camera.project(object.position);
  // Python's round() (CLEVR's) rounds halves to even, as nearbyint does by default.
  return {std::nearbyint(p[0]), std::nearbyint(p[1]), p[2]};
}

namespace {

/// Running min/max of projected points and spheres, in pixel-edge coordinates.
class Extent {
 public:
  explicit Extent(const Camera& cam) : cam_(cam) {}

  void add_point(const Vec3& world) {
    const Point3 p = cam_.project(world.point());
    umin_ = std::min(umin_, p[0]);
    umax_ = std::max(umax_, p[0]);
    vmin_ = std::min(vmin_, p[1]);
    vmax_ = std::max(vmax_, p[1]);
  }

  /// The exact image extent of a sphere (docs/semantics.md, Boxes): tangent columns and rows.
  void add_sphere(const Vec3& world_center, double r) {
    if (r <= 0) {
      add_point(world_center);
      return;
    }
    const Point3 s = cam_.to_camera(world_center.point());
    const double sz = s[2];
    const double denom = sz * sz - r * r;
    if (denom <= 0) {  // the camera is inside or touching the sphere: no finite extent
      umin_ = vmin_ = -std::numeric_limits<double>::infinity();
      umax_ = vmax_ = std::numeric_limits<double>::infinity();
      return;
    }
    const double f = cam_.focal;
    auto range = [&](double sx, double c, double* lo, double* hi) {
      const double root = r * std::sqrt(std::max(0.0, sx * sx + sz * sz - r * r));
      const double a0 = f * (sx * sz - root) / denom + c;
      const double a1 = f * (sx * sz + root) / denom + c;
      *lo = std::min(*lo, std::min(a0, a1));
      *hi = std::max(*hi, std::max(a0, a1));
    };
    range(s[0], cam_.cx, &umin_, &umax_);
    range(s[1], cam_.cy, &vmin_, &vmax_);
  }

  Box box() const { return {umin_, vmin_, umax_, vmax_}; }

 private:
  const Camera& cam_;
  double umin_ = std::numeric_limits<double>::infinity();
  double umax_ = -std::numeric_limits<double>::infinity();
  double vmin_ = std::numeric_limits<double>::infinity();
  double vmax_ = -std::numeric_limits<double>::infinity();
};

constexpr int kRimSamples = 180;  // per circle; the chord error is below 1e-4 r

}  // namespace

Box project_box(const SampledObject& object, const Camera& camera, BoxModel model) {
  const Primitive prim = make_primitive(object);
  const double r = object.radius;
  const bool sharp = model == BoxModel::clevr_corners;
  Extent ext(camera);
  // A world point from object-frame coordinates (units of r).
  auto world = [&](double lx, double ly, double lz) {
    return prim.center + prim.to_world_dir(Vec3(lx, ly, lz)) * r;
  };
  auto add_circle = [&](double lz, double rho, double sphere_r) {
    for (int k = 0; k < kRimSamples; ++k) {
      const double a = 2.0 * M_PI * k / kRimSamples;
      ext.add_sphere(world(rho * std::cos(a), rho * std::sin(a), lz), sphere_r);
    }
  };
  switch (object.shape) {
    case Shape::sphere: ext.add_sphere(prim.center, r); break;
    case Shape::cube:
    case Shape::cuboid: {
      // A rounded box is its inner box grown by a ball, so its extreme points lie on the
      // balls around the inner corners.
      const Vec3 h = box_half_extents(object.shape);
      const double bevel = sharp ? 0.0 : kBoxBevel;
      for (int corner = 0; corner < 8; ++corner) {
        const double sx = (corner & 1) ? 1 : -1, sy = (corner & 2) ? 1 : -1,
                     sz = (corner & 4) ? 1 : -1;
        ext.add_sphere(world(sx * (h.x - bevel), sy * (h.y - bevel), sz * (h.z - bevel)),
                       bevel * r);
      }
      break;
    }
    case Shape::cylinder: {
      const double bevel = sharp ? 0.0 : kCylinderBevel;
      add_circle(-(1.0 - bevel), 1.0 - bevel, bevel * r);
      add_circle(1.0 - bevel, 1.0 - bevel, bevel * r);
      break;
    }
    case Shape::cone:
      add_circle(-1.0, 1.0, 0.0);
      ext.add_point(world(0, 0, 1));
      break;
    case Shape::bowl: {
      // The lower hemisphere: its silhouette is the sphere's where the tangent point is
      // below the rim, the rim circle otherwise; dense samples of both cover either case.
      add_circle(0.0, 1.0, 0.0);
      constexpr int kRings = 45;
      for (int i = 1; i <= kRings; ++i) {
        const double el = -0.5 * M_PI * i / kRings;
        if (i == kRings) {
          ext.add_point(world(0, 0, -1));
        } else {
          add_circle(std::sin(el), std::cos(el), 0.0);
        }
      }
      break;
    }
  }
  return ext.box();
}

Box clip_box(const Box& box, int width, int height) {
  Box b;
  b.x1 = std::clamp(box.x1, 0.0, static_cast<double>(width));
  b.x2 = std::clamp(box.x2, 0.0, static_cast<double>(width));
  b.y1 = std::clamp(box.y1, 0.0, static_cast<double>(height));
  b.y2 = std::clamp(box.y2, 0.0, static_cast<double>(height));
  return b;
}

}  // namespace curio::render
