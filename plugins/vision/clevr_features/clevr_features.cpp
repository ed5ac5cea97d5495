// SPDX-License-Identifier: MIT
// The clevr_features visual system: the "clevr" extractor (colour of the box centre,
// highlight and reflection statistics, HOG and silhouette, perspective-normalised size; see
// docs/vision.md) with one small MLP per attribute concept.
#include <curio/plugin.hpp>
#include <curio/vision/feature_visual_system.hpp>

namespace {

class ClevrFeatures final : public curio::vision::FeatureVisualSystem {
 public:
  ClevrFeatures() : FeatureVisualSystem(curio::vision::make_clevr_extractor()) {}
};

}  // namespace

CURIO_REGISTER_VISUAL_SYSTEM(ClevrFeatures, "clevr_features", "1.0.0",
                             "hand-made CLEVR box features (colour, material, shape, size) + "
                             "one MLP per concept")
