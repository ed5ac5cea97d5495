// SPDX-License-Identifier: MIT
// render/lighting.cpp: lamps, soft shadows, ambient occlusion and the materials.
//
// The numbers were tuned by eye and by pixel statistics against the real CLEVR v1.0 renders
// in data/clevr-real (docs/renderer.md): the ground is brightest towards the bottom
// right, where the key lamp stands beyond the frame, and fades to a flat grey far away;
// rubber is matte; metal mirrors a grey backdrop and a darker surround, with small,
// saturated lamp highlights.

#include "render/lighting.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace curio::render {

namespace {

// ---- tuned constants ------------------------------------------------------------------------
// Fitted or tuned against the 30 real renders (docs/renderer.md has the method and the
// residuals): the bare ground by least squares, objects and shadows by comparing curio's
// re-renders of the real scene graphs with the real images, region by region.

constexpr double kGroundAlbedo = 0.70;
// Environment irradiance on an unoccluded upward surface. With the lamps below it gives the
// real renders' bare ground: a least-squares fit of ambient and lamp powers, with the lamp
// positions refined by random search, to the ground pixels of the 30 real renders away
// from their objects (rms 0.016 in linear light over all images, most of it lamp jitter).
constexpr double kAmbient = 0.195;

struct LampSpec {
  double r, g, b;  // power: irradiance = power * cos * lobe / distance^2
};
// The fit makes the key lamp slightly warm and the fill lamp slightly cool.
constexpr LampSpec kLampSpecs[kNumLamps] = {
    {5.89, 5.39, 4.80},  // key
    {2.78, 2.74, 2.65},  // back
    {1.80, 1.95, 2.42},  // fill
};
// Radius of the lamps' disks for shadows: sharp contact shadows that soften with distance.
constexpr double kLampSize = 0.6;

// Ambient occlusion: an object blocks cos * (R / d)^4 of the environment. The physical
// sphere form factor, cos * (R / d)^2, darkens the ground too far out compared with the
// real renders, which are dark right at the contact and clear a radius away.
constexpr double kMaxOcclusion = 0.9;
constexpr double kAoRange = 8.0;  // occluders further than this many radii are ignored
// An occluding object returns this share of its albedo in place of the sky it hides.
constexpr double kBleed = 0.8;
// A surface facing straight down gets this share of the ambient light (the ground below is
// darker than the sky above); lit rubber came out 5 sRGB levels too bright without it.
constexpr double kGroundBounce = 0.6;

constexpr double kRubberSheen = 0.04;  // CLEVR's rubber has a faint, broad sheen (cos^16)
double pow16(double x) {
  x *= x;
  x *= x;
  x *= x;
  return x * x;
}

constexpr double kMetalDiffuse = 0.02;  // metal is nearly all mirror
constexpr double kFresnel = 0.5;        // damped Schlick term: real metal stays saturated
// Lamps seen in the metal mirror: disks of this radius with a soft rim (relative width).
constexpr double kHighlightSize = 1.0;
constexpr double kHighlightBlur = 0.5;

// The environment metal reflects (sky_radiance): a grey backdrop behind the scene and a
// darker surround; the backdrop covers directions whose horizontal part points behind
// (cosine with "behind" from kBackLo to kBackHi) and whose height z runs to kElevLo..kElevHi.
constexpr double kSkyDark = 0.05;
constexpr double kSkyBackdrop = 0.12;
constexpr double kBackLo = -0.3;
constexpr double kBackHi = 0.5;
constexpr double kElevLo = 0.45;
constexpr double kElevHi = 0.8;

// Shadow-ray counts from which a lamp's rays may stop after the first half (see
// lamp_arrival).
constexpr int kEarlyOutRays = 8;

constexpr double kRayOffset = 1e-5;  // world units: keeps secondary rays off their surface

/// Ambient occluder of each shape: a sphere at (0, 0, z) with radius k, units of r.
struct Occluder {
  double z, k;
};
Occluder occluder_of(Shape s) {
  switch (s) {
    case Shape::sphere: return {0.0, 1.0};
    case Shape::cube: return {0.0, 1.12};
    case Shape::cylinder: return {0.0, 1.05};
    case Shape::cuboid: return {0.0, 1.15};
    case Shape::bowl: return {-0.45, 0.8};
    case Shape::cone: return {-0.4, 0.8};
  }
  return {0.0, 1.0};
}

// ---- sampling helpers -----------------------------------------------------------------------

uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}
double to_unit(uint32_t x) { return (x >> 8) * (1.0 / 16777216.0); }

double frac(double v) { return v - std::floor(v); }

/// cos and sin of the golden-angle spiral's m-th angle, 2 pi frac(m / phi), tabulated:
/// shadow rays need them by the million.
std::pair<double, double> spiral_angle(int m) {
  constexpr double kInvPhi = 0.6180339887498949;
  auto angle = [](int i) { return 2.0 * M_PI * frac(i * kInvPhi); };
  constexpr int kTable = 1024;
  static const std::vector<std::pair<double, double>> table = [&] {
    std::vector<std::pair<double, double>> t(kTable);
    for (int i = 0; i < kTable; ++i) t[i] = {std::cos(angle(i)), std::sin(angle(i))};
    return t;
  }();
  if (m < kTable) return table[m];
  return {std::cos(angle(m)), std::sin(angle(m))};
}

/// Bit-reversed k among `n` (a power of two), so that any leading half of the order is
/// spread over the whole spiral; identity otherwise.
int spread_order(int k, int n) {
  if (n & (n - 1)) return k;
  int r = 0;
  for (int bit = 1; bit < n; bit <<= 1) r = (r << 1) | ((k & bit) ? 1 : 0);
  return r;
}

/// Two orthonormal vectors perpendicular to unit w.
void basis(const Vec3& w, Vec3* u, Vec3* v) {
  const Vec3 a = std::abs(w.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  *u = normalize(cross(w, a));
  *v = cross(w, *u);
}

// ---- light transport pieces -----------------------------------------------------------------

/// The objects in `within` that might block a shadow ray from `origin` (or from within
/// `extra` of it) to any point of the lamp's disk. `self` is the surface origin lies on.
ObjectMask lamp_candidates(const RayCaster& caster, const Lamp& lamp, int lamp_index,
                           const Vec3& origin, int self, double extra, ObjectMask within) {
  if (lamp_index < caster.target_count()) {
    if (self == kGround) return caster.near_ground_segment(lamp_index, origin, extra, within);
    if (self >= 0 && extra == 0.0)
      return caster.near_object_segment(lamp_index, self, origin, within);
  }
  return caster.near_segment(origin, lamp.position, lamp.size + extra, extra, within);
}

/// Irradiance-like lamp term without the surface cosine: power * lobe / d^2 times the
/// unoccluded share of the lamp disk. *to_lamp receives the unit direction to the lamp.
Vec3 lamp_arrival(const RayCaster& caster, const Lamp& lamp, int lamp_index, const Vec3& p,
                  const Vec3& n, int self, const SampleSlot& slot, Vec3* to_lamp) {
  const Vec3 L = lamp.position - p;
  const double dist2 = dot(L, L);
  const double dist = std::sqrt(dist2);
  const Vec3 l = L / dist;
  *to_lamp = l;
  const double lobe = std::max(0.0, -dot(lamp.axis, l));
  if (lobe <= 0) return {};
  const Vec3 origin = p + n * kRayOffset;
  // A superset of the blockers gives the same answer (every candidate is ray-tested).
  const ObjectMask near =
      self == kGround && slot.ground_candidates
          ? slot.ground_candidates[lamp_index]
          : lamp_candidates(caster, lamp, lamp_index, origin, self, 0.0, kAllObjects);
  double visible = 1.0;
  if (near) {
    // Stratified points on the lamp disk (Vogel's golden-angle spiral: radius from
    // m / total, angle m / phi), shifted and rotated per pixel and lamp so that neighbouring
    // pixels sample the disk differently.
    Vec3 bu, bv;
    basis(l, &bu, &bv);
    const uint32_t h = hash32(slot.pixel_hash ^ (0x9e3779b9U * (lamp_index + 1)));
    const double r1 = to_unit(h), r2 = to_unit(hash32(h));
    const double rot_c = std::cos(2.0 * M_PI * r2), rot_s = std::sin(2.0 * M_PI * r2);
    const int rays = slot.shadow_rays;
    const int total = slot.count * rays;
    const int skip = self >= 0 && caster.primitives()[self].convex ? self : -1;
    int open = 0, cast = 0;
    for (int k = 0; k < rays; ++k) {
      // With many rays, stop after the first half when it agrees: the point is fully lit
      // or fully shadowed (the conservative candidate test marks far more ground than the
      // true penumbrae).
      if (k == rays / 2 && rays >= kEarlyOutRays && (open == 0 || open == cast)) break;
      const int m = slot.index * rays + spread_order(k, rays);
      const double rad = lamp.size * std::sqrt(frac((m + 0.5) / total + r1));
      const auto [c0, s0] = spiral_angle(m);
      const double c = c0 * rot_c - s0 * rot_s, s = s0 * rot_c + c0 * rot_s;
      const Vec3 target = lamp.position + bu * (rad * c) + bv * (rad * s);
      Vec3 sd = target - origin;
      const double sl = length(sd);
      sd = sd / sl;
      ++cast;
      if (!caster.occluded(origin, sd, 0.0, sl, near, skip)) ++open;
    }
    visible = static_cast<double>(open) / cast;
  }
  return lamp.power * (lobe * visible / dist2);
}

/// Ambient light reaching p: objects block the environment (analytic sphere occluders) and
/// send back some of their own colour in its place (the colour bleeding of the real renders).
Vec3 ambient_light(const std::vector<SurfaceInfo>& surf, const LightRig& rig, const Vec3& p,
                   const Vec3& n, int self, ObjectMask within) {
  double occ = 0;
  Vec3 bleed;
  const size_t count = surf.size();
  within &= count >= 64 ? kAllObjects : (ObjectMask{1} << count) - 1;  // kAllObjects: 64 bits
  if (self >= 0) within &= surf[self].ao_near & ~(ObjectMask{1} << self);
  for (ObjectMask m = within; m; m &= m - 1) {
    const int i = __builtin_ctzll(m);
    const SurfaceInfo& o = surf[i];
    const Vec3 w = o.ao_center - p;
    const double d2 = dot(w, w);
    const double rad2 = o.ao_radius * o.ao_radius;
    if (d2 > kAoRange * kAoRange * rad2) continue;  // too far to matter
    const double cos_t = dot(n, w) / std::sqrt(d2);
    if (cos_t <= 0) continue;
    const double f = std::min(1.0, rad2 / d2);
    const double share = cos_t * f * f;
    occ += share;
    bleed += o.albedo * (share * kBleed);
  }
  if (occ > kMaxOcclusion) {
    bleed *= kMaxOcclusion / occ;
    occ = kMaxOcclusion;
  }
  // The environment is the sky above and the darker ground below: a surface facing down
  // sees less of it than one facing up.
  const double up = 0.5 * (1.0 + n.z);
  const double hemi = up + (1.0 - up) * kGroundBounce;
  return mul(rig.ambient, Vec3(1 - occ, 1 - occ, 1 - occ) * hemi + bleed);
}

/// Diffuse irradiance at p (ambient plus lamps) and the lamps' arrival terms.
struct LightAtPoint {
  Vec3 diffuse;
  std::array<Vec3, kNumLamps> arrival;
  std::array<Vec3, kNumLamps> dir;
};

LightAtPoint gather(const RayCaster& caster, const LightRig& rig,
                    const std::vector<SurfaceInfo>& surf, const Vec3& p, const Vec3& n, int self,
                    const SampleSlot& slot) {
  LightAtPoint out;
  out.diffuse =
      ambient_light(surf, rig, p, n, self, self == kGround ? slot.ground_ao : kAllObjects);
  for (int i = 0; i < kNumLamps; ++i) {
    out.arrival[i] = lamp_arrival(caster, rig.lamps[i], i, p, n, self, slot, &out.dir[i]);
    const double cos_s = dot(n, out.dir[i]);
    if (cos_s > 0) out.diffuse += out.arrival[i] * cos_s;
  }
  return out;
}

Vec3 reflect(const Vec3& d, const Vec3& n) { return d - n * (2.0 * dot(d, n)); }

}  // namespace

void register_lamps(const LightRig& rig, RayCaster* caster) {
  for (const Lamp& lamp : rig.lamps) caster->add_target(lamp.position, lamp.size);
}

LightRig make_light_rig(const SampledScene& scene) {
  LightRig rig;
  for (int i = 0; i < kNumLamps; ++i) {
    Lamp& lamp = rig.lamps[i];
    lamp.position = Vec3(scene.lamp_positions[i]);
    lamp.axis = normalize(-lamp.position);
    lamp.size = kLampSize;
    lamp.power = Vec3(kLampSpecs[i].r, kLampSpecs[i].g, kLampSpecs[i].b);
  }
  rig.ambient = Vec3(kAmbient, kAmbient, kAmbient);
  return rig;
}

std::array<Point3, kNumLamps> base_lamp_positions() {
  // Key to the camera's right and in front of it, fill to its left, back lamp behind the
  // scene and high (placed to reproduce the shadow directions of the real renders).
  return {{{6.02, -2.78, 3.77}, {-1.10, 2.70, 5.42}, {-4.79, -4.56, 2.93}}};
}

std::vector<SurfaceInfo> make_surfaces(const SampledScene& scene) {
  std::vector<SurfaceInfo> out;
  std::vector<Primitive> prims;
  for (const auto& obj : scene.objects) {
    // CLEVR hands c / 255 to Blender as a linear colour; the renders bear this out (lit
    // rubber is a constant fraction of c / 255 per channel, in linear light).
    SurfaceInfo s;
    s.albedo = Vec3(obj.srgb[0] / 255.0, obj.srgb[1] / 255.0, obj.srgb[2] / 255.0);
    s.material = obj.material;
    const Occluder oc = occluder_of(obj.shape);
    s.ao_center = Vec3(obj.position) + Vec3(0, 0, oc.z * obj.radius);
    s.ao_radius = oc.k * obj.radius;
    out.push_back(s);
    prims.push_back(make_primitive(obj));
  }
  // Who can occlude whom: j's occlusion range must reach i's bounding sphere.
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = 0; j < out.size(); ++j) {
      const double reach = kAoRange * out[j].ao_radius + prims[i].bound_radius;
      const Vec3 d = out[j].ao_center - prims[i].bound_center;
      if (dot(d, d) <= reach * reach) out[i].ao_near |= ObjectMask{1} << j;
    }
  return out;
}

ObjectMask ambient_candidates(const std::vector<SurfaceInfo>& surf, const Vec3& p, double slack) {
  ObjectMask mask = 0;
  for (size_t i = 0; i < surf.size(); ++i) {
    const double reach = kAoRange * surf[i].ao_radius + slack;
    const Vec3 d = surf[i].ao_center - p;
    if (dot(d, d) <= reach * reach) mask |= ObjectMask{1} << i;
  }
  return mask;
}

void ground_lamp_candidates(const RayCaster& caster, const LightRig& rig, const Vec3& p,
                            double slack, const ObjectMask within[kNumLamps],
                            ObjectMask out[kNumLamps]) {
  const Vec3 start = p + Vec3(0, 0, kRayOffset);
  for (int i = 0; i < kNumLamps; ++i)
    out[i] = within && within[i] == 0 ? 0
                                      : lamp_candidates(caster, rig.lamps[i], i, start, kGround,
                                                        slack, within ? within[i] : kAllObjects);
}

Vec3 sky_radiance(const Vec3& dir) {
  // CLEVR's studio: a grey backdrop behind the scene (the flat grey at the top of every
  // render) and darkness towards the camera and overhead. Metal shows it: the rims of
  // spheres and the tops of cylinders are light, their camera-facing middles dark.
  constexpr double kBehindX = -0.754490, kBehindY = 0.656311;  // base_directions().behind
  const double h = std::sqrt(dir.x * dir.x + dir.y * dir.y);
  const double back = h > 1e-9 ? (dir.x * kBehindX + dir.y * kBehindY) / h : 0.0;
  auto smooth = [](double lo, double hi, double v) {
    const double x = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  };
  const double w = smooth(kBackLo, kBackHi, back) * (1.0 - smooth(kElevLo, kElevHi, dir.z));
  const double v = kSkyDark + (kSkyBackdrop - kSkyDark) * w;
  return {v, v, v};
}

double linear_to_srgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

uint8_t linear_to_srgb8(double v) {
  // 2^16 steps of linear light are finer than one 8-bit sRGB step everywhere (the curve's
  // steepest slope, 12.92 at 0, makes an 8-bit step 1/3295 of linear range).
  constexpr int kSteps = 1 << 16;
  static const std::vector<uint8_t> table = [] {
    std::vector<uint8_t> t(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i)
      t[i] = static_cast<uint8_t>(std::lround(linear_to_srgb(double(i) / kSteps) * 255.0));
    return t;
  }();
  v = std::clamp(v, 0.0, 1.0);
  return table[static_cast<int>(v * kSteps + 0.5)];
}

Vec3 shade(const RayCaster& caster, const LightRig& rig, const std::vector<SurfaceInfo>& surf,
           const Hit& hit, const Vec3& dir, const SampleSlot& slot, int depth) {
  if (hit.object == kNoHit) return sky_radiance(dir);
  const Vec3& p = hit.point;
  const Vec3& n = hit.normal;
  const int self = hit.object;
  const LightAtPoint light = gather(caster, rig, surf, p, n, self, slot);
  if (self == kGround) return light.diffuse * kGroundAlbedo;

  const SurfaceInfo& s = surf[self];
  const Vec3 view = -dir;
  if (s.material == Material::rubber || depth > 0) {
    // Matte, with a faint broad sheen. Metal seen in a mirror is drawn the same way: one
    // bounce is all the budget allows, and the reflection is small on screen.
    Vec3 out = mul(s.albedo, light.diffuse);
    for (int i = 0; i < kNumLamps; ++i) {
      const Vec3 h = normalize(light.dir[i] + view);
      const double nh = dot(n, h);
      if (nh > 0 && dot(n, light.dir[i]) > 0) out += light.arrival[i] * (kRubberSheen * pow16(nh));
    }
    return out;
  }

  // Metal: a coloured mirror (a damped Schlick Fresnel term whitens grazing angles a
  // little), a trace of diffuse colour, and the lamps' mirror images.
  const double cos_v = std::clamp(dot(n, view), 0.0, 1.0);
  const double g = 1.0 - cos_v;
  const double fw = kFresnel * (g * g) * (g * g) * g;
  const Vec3 fresnel = s.albedo * (1.0 - fw) + Vec3(fw, fw, fw);
  const Vec3 rdir = normalize(reflect(dir, n));
  Hit rhit;
  const int skip = caster.primitives()[self].convex ? self : -1;
  caster.nearest(p + n * kRayOffset, rdir, 0.0, 1e9, kAllObjects, skip, &rhit);
  SampleSlot inner = slot;
  inner.shadow_rays = 1;              // reflected shadows need less precision
  inner.ground_candidates = nullptr;  // the mirrored ground point is elsewhere
  inner.ground_ao = kAllObjects;
  const Vec3 reflected = shade(caster, rig, surf, rhit, rdir, inner, depth + 1);
  Vec3 out = mul(fresnel, reflected) + mul(s.albedo, light.diffuse) * kMetalDiffuse;
  // The lamps seen in the mirror: a disk of the lamp's radiance, with a soft rim for the
  // slight gloss of CLEVR's metal. This gives the small, saturated highlights of the real
  // renders (a Blinn-Phong lobe either blurs them or makes them too faint).
  for (int i = 0; i < kNumLamps; ++i) {
    const Vec3 to_lamp = rig.lamps[i].position - p;
    const double dist = length(to_lamp);
    const double angle = std::acos(std::clamp(dot(rdir, to_lamp / dist), -1.0, 1.0));
    const double radius = std::atan(kHighlightSize / dist);
    const double lo = radius * (1.0 - kHighlightBlur), hi = radius * (1.0 + kHighlightBlur);
    if (angle >= hi) continue;
    const double x = std::clamp((hi - angle) / (hi - lo), 0.0, 1.0);
    const double cover = x * x * (3.0 - 2.0 * x);
    const double radiance_scale = dist * dist / (M_PI * kHighlightSize * kHighlightSize);
    out += mul(light.arrival[i], (fresnel + Vec3(1, 1, 1)) * 0.5) * (radiance_scale * cover);
  }
  return out;
}

}  // namespace curio::render
