// SPDX-License-Identifier: MIT
// vision/extractor_base.hpp: the part every box-feature extractor shares: colour planes once
// per image, one describe() call per box, names from a describing pass on a dummy image.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include <curio/vision/features.hpp>

#include "vision/feature_writer.hpp"
#include "vision/image_ops.hpp"

namespace curio::vision {

class BoxFeatureExtractor : public FeatureExtractor {
 public:
  int dimension() const override;
  std::vector<std::string> feature_names() const override;
  FeatureMatrix extract(const PixelImage& image, const std::vector<Box>& boxes) const override;

 protected:
  /// Appends the features of box `index` of `boxes`, whose masks (for all boxes of the
  /// image) are `masks`. Must append the same number of values for every input (fallback
  /// values where a region is empty).
  virtual void describe(const ops::ColourPlanes& planes, const std::vector<Box>& boxes,
                        const std::vector<ops::BoxMasks>& masks, int index,
                        FeatureWriter& out) const = 0;

 private:
  // Filled once, on first use, by a describing pass (thread-safe through call_once).
  mutable std::vector<std::string> names_;
  mutable std::once_flag described_;
  const std::vector<std::string>& names() const;
};

}  // namespace curio::vision
