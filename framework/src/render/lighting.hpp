// SPDX-License-Identifier: MIT
// render/lighting.hpp: CLEVR-like lamps, ambient light and the three materials' shading.
#pragma once

#include <array>
#include <cstdint>
#include <curio/render/render.hpp>
#include <vector>

#include "render/raycaster.hpp"
#include "render/vec3.hpp"

namespace curio::render {

/// A round area lamp that faces the world origin (CLEVR's lamps track the scene centre).
struct Lamp {
  Vec3 position;
  Vec3 axis;          ///< unit emission direction (towards the origin)
  double size = 0.6;  ///< radius of the emitting disk, world units
  Vec3 power;         ///< linear RGB; irradiance = power * cos * lobe / distance^2
};

/// Everything that lights a scene.
struct LightRig {
  std::array<Lamp, kNumLamps> lamps;
  Vec3 ambient;  ///< irradiance from the environment, before occlusion
};

LightRig make_light_rig(const SampledScene& scene);
/// Lets `caster` precompute the ground's shadow-candidate boxes for the rig's lamps (an
/// optional speed-up of shading; the image is the same without it).
void register_lamps(const LightRig& rig, RayCaster* caster);

/// Per-object surface description, linear RGB.
struct SurfaceInfo {
  Vec3 albedo;
  Material material = Material::rubber;
  Vec3 ao_center;  ///< the sphere that stands in for the object as an occluder
  double ao_radius = 1;
  ObjectMask ao_near = 0;  ///< objects close enough to occlude light on this one
};
std::vector<SurfaceInfo> make_surfaces(const SampledScene& scene);
/// The objects that can occlude ambient light at some point within `slack` of p.
ObjectMask ambient_candidates(const std::vector<SurfaceInfo>& surf, const Vec3& p, double slack);

/// Which stratified light sample a shading call uses: sample `index` of `count` for the
/// pixel with hash `pixel_hash` (a fixed function of the pixel, never of time or threads).
struct SampleSlot {
  uint32_t pixel_hash = 0;
  int index = 0;
  int count = 1;
  int shadow_rays = 1;  ///< shadow rays per lamp for this shading call
  /// When set: for each lamp, a superset of the objects that can shadow it from ground
  /// points of this pixel (see ground_lamp_candidates); saves recomputing them per sample.
  const ObjectMask* ground_candidates = nullptr;
  /// For ground points of this pixel: a superset of the objects that occlude ambient light.
  ObjectMask ground_ao = kAllObjects;
};

/// Radiance (linear RGB) leaving `hit` towards the viewer along -dir. `depth` counts the
/// mirror bounces already taken (metal reflects once).
Vec3 shade(const RayCaster& caster, const LightRig& rig, const std::vector<SurfaceInfo>& surf,
           const Hit& hit, const Vec3& dir, const SampleSlot& slot, int depth);

/// For each lamp, the objects (of within[lamp], when given: a superset computed for a
/// larger area) that can shadow it from any ground point within `slack` of the ground
/// point p. All zero: the ground there is smooth, and one sample per pixel shades it as
/// well as many.
void ground_lamp_candidates(const RayCaster& caster, const LightRig& rig, const Vec3& p,
                            double slack, const ObjectMask within[kNumLamps],
                            ObjectMask out[kNumLamps]);

/// Radiance of the environment seen along `dir` (what metal reflects where nothing is).
Vec3 sky_radiance(const Vec3& dir);

/// sRGB transfer of a linear value (clamped to [0, 1]).
double linear_to_srgb(double v);
/// The same, rounded to 8 bits (a table lookup).
uint8_t linear_to_srgb8(double v);

}  // namespace curio::render
