// SPDX-License-Identifier: MIT
// The arid_features visual system: the "arid" extractor for real photographs (colour
// histograms, LBP and gradient texture, silhouette and box shape; see docs/vision.md) with
// one small MLP per attribute concept.
#include <curio/plugin.hpp>
#include <curio/vision/feature_visual_system.hpp>

namespace {

class AridFeatures final : public curio::vision::FeatureVisualSystem {
 public:
  AridFeatures() : FeatureVisualSystem(curio::vision::make_arid_extractor()) {}
};

}  // namespace

CURIO_REGISTER_VISUAL_SYSTEM(AridFeatures, "arid_features", "1.0.0",
                             "hand-made photo box features (colour, texture, shape) + one MLP "
                             "per concept")
