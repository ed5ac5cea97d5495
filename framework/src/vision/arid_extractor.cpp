// SPDX-License-Identifier: MIT
// vision/arid_extractor.cpp: the "arid" extractor for real photographs (docs/vision.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "vision/descriptors.hpp"
#include "vision/extractor_base.hpp"

namespace curio::vision {
namespace {

/// HSV joint histogram (8 hues x 3 saturations x 3 values) of a region, Hellinger-mapped:
/// the classic colour descriptor for photographs, where a box holds several colours.
void append_hsv_histogram(const ops::ColourPlanes& p, const ops::Rect& r, FeatureWriter& out) {
  std::array<float, 72> hist{};
  std::vector<float> hue(8);
  double total = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = p.at(x, y);
      std::fill(hue.begin(), hue.end(), 0.0f);
      ops::add_circular(hue, p.hue[i], 1.0f);
      std::array<float, 3> sat{}, val{};
      ops::add_linear(sat.data(), 3, 0.0f, 1.0f, p.saturation[i], 1.0f);
      ops::add_linear(val.data(), 3, 0.0f, 1.0f, p.value[i], 1.0f);
      for (int h = 0; h < 8; ++h) {
        if (hue[h] <= 0) continue;
        for (int s = 0; s < 3; ++s)
          for (int v = 0; v < 3; ++v) hist[(h * 3 + s) * 3 + v] += hue[h] * sat[s] * val[v];
      }
      total += 1.0;
    }
  for (float& v : hist) v = total > 0 ? std::sqrt(v / static_cast<float>(total)) : 0.0f;
  out.add_all("hsv_hist", hist.data(), hist.size(), 1.5);
}

class AridExtractor final : public BoxFeatureExtractor {
 public:
  std::string name() const override { return "arid"; }
  std::string version() const override { return "2"; }

 protected:
  void describe(const ops::ColourPlanes& planes, const std::vector<Box>& boxes,
                const std::vector<ops::BoxMasks>& all_masks, int index,
                FeatureWriter& out) const override {
    const ops::BoxMasks& masks = all_masks[index];
    // A photo's background is clutter, not a floor: colour and texture come from the box's
    // centre unweighted, and the foreground estimate only shapes the silhouette.
    const ops::Rect centre_rect = ops::central(masks.rect, 0.6);
    const desc::WeightedRegion centre{&planes, &masks, centre_rect, false};

    out.group("color.");
    const double chroma = desc::append_colour(centre, out);
    append_hsv_histogram(planes, centre_rect, out);
    out.group("texture.");
    desc::append_material(centre, chroma, out);
    std::vector<float> lbp;
    ops::append_lbp(ops::resample(planes.L, planes.width, masks.rect, 48), lbp);
    ops::append_lbp(ops::resample(planes.L, planes.width, centre_rect, 24), lbp);
    for (float& v : lbp) v = std::sqrt(v);
    out.add_all("lbp", lbp, 1.5);
    out.group("shape.");
    std::vector<float> hog;
    ops::append_hog(ops::resample(planes.L, planes.width, masks.rect, 32), 8, 9, hog);
    out.add_all("hog", hog, 3.0);
    desc::append_silhouette(masks, out);
    out.group("geometry.");
    desc::append_geometry(boxes[index], planes.width, planes.height, false, 0.0, out);
  }
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_arid_extractor() {
  return std::make_unique<AridExtractor>();
}

}  // namespace curio::vision
