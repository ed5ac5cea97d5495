// SPDX-License-Identifier: MIT
// An out-of-tree visual system built on curio::vision: the mean colour of the pixels in
// each box (3 numbers) as its frozen features, and curio's per-concept MLPs on top. It can
// learn colour and little else, which is what an extractor this small should do.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <curio/plugin.hpp>
#include <curio/vision/feature_visual_system.hpp>

namespace {

class BoxMeanColour final : public curio::vision::FeatureExtractor {
 public:
  std::string name() const override { return "box_mean_colour"; }
  std::string version() const override { return "1"; }
  int dimension() const override { return 3; }
  std::vector<std::string> feature_names() const override { return {"blue", "green", "red"}; }

  curio::vision::FeatureMatrix extract(const curio::vision::PixelImage& image,
                                       const std::vector<curio::Box>& boxes) const override {
    curio::vision::FeatureMatrix rows(static_cast<int>(boxes.size()), 3);
    for (size_t b = 0; b < boxes.size(); ++b) {
      double sum[3] = {0, 0, 0};
      long count = 0;
      const curio::Box& box = boxes[b];
      const int x1 = std::max(0, static_cast<int>(box.x1));
      const int x2 = std::min(image.width, static_cast<int>(box.x2));
      const int y2 = std::min(image.height, static_cast<int>(box.y2));
      for (int y = std::max(0, static_cast<int>(box.y1)); y < y2; ++y) {
        for (int x = x1; x < x2; ++x) {
          const uint8_t* p = image.pixel(x, y);
          for (int c = 0; c < 3; ++c) sum[c] += p[c];
          ++count;
        }
      }
      for (int c = 0; c < 3; ++c) {
        rows(static_cast<int>(b), c) = count ? static_cast<float>(sum[c] / count / 255.0) : 0.f;
      }
    }
    return rows;
  }
};

class BoxColourVision final : public curio::vision::FeatureVisualSystem {
 public:
  BoxColourVision() : FeatureVisualSystem(std::make_unique<BoxMeanColour>()) {}
};

}  // namespace

CURIO_REGISTER_VISUAL_SYSTEM(BoxColourVision, "box_colour", "1.0.0",
                             "mean box colour features + one MLP per concept (out-of-tree example)")
