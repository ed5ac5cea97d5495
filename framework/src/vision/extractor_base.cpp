// SPDX-License-Identifier: MIT
// vision/extractor_base.cpp: per-image driver of box-feature extractors, and the registry.
#include "vision/extractor_base.hpp"

#include <curio/errors.hpp>

namespace curio::vision {

const std::vector<std::string>& BoxFeatureExtractor::names() const {
  std::call_once(described_, [this] {
    // Any image will do: the layout of a feature vector never depends on the pixels.
    const PixelImage image = PixelImage::filled(64, 48, 128, 128, 128);
    ops::ColourPlanes planes;
    ops::colour_planes(image, planes);
    const std::vector<Box> boxes{{16, 12, 40, 36}};
    const std::vector<ops::BoxMasks> masks = ops::image_masks(planes, boxes);
    std::vector<float> values;
    FeatureWriter writer(values, &names_);
    describe(planes, boxes, masks, 0, writer);
  });
  return names_;
}

int BoxFeatureExtractor::dimension() const { return static_cast<int>(names().size()); }

std::vector<std::string> BoxFeatureExtractor::feature_names() const { return names(); }

FeatureMatrix BoxFeatureExtractor::extract(const PixelImage& image,
                                           const std::vector<Box>& boxes) const {
  const int dim = dimension();
  FeatureMatrix out(static_cast<Eigen::Index>(boxes.size()), dim);
  if (boxes.empty()) return out;
  if (image.width <= 0 || image.height <= 0)
    throw Error("feature extractor '" + name() + "': empty image");
  thread_local ops::ColourPlanes planes;
  ops::colour_planes(image, planes);
  const std::vector<ops::BoxMasks> masks = ops::image_masks(planes, boxes);
  std::vector<float> values;
  values.reserve(static_cast<size_t>(dim));
  for (size_t i = 0; i < boxes.size(); ++i) {
    values.clear();
    FeatureWriter writer(values, nullptr);
    describe(planes, boxes, masks, static_cast<int>(i), writer);
    if (static_cast<int>(values.size()) != dim)
      throw Error("feature extractor '" + name() + "' wrote " + std::to_string(values.size()) +
                  " values for a box, expected " + std::to_string(dim));
    for (int d = 0; d < dim; ++d) out(static_cast<Eigen::Index>(i), d) = values[d];
  }
  return out;
}

std::unique_ptr<FeatureExtractor> make_extractor(const std::string& name) {
  if (name == "clevr") return make_clevr_extractor();
  if (name == "arid") return make_arid_extractor();
  throw ConfigError("unknown feature extractor '" + name + "'; known: arid, clevr");
}

}  // namespace curio::vision
