// SPDX-License-Identifier: MIT
// vision/clevr_extractor.cpp: the "clevr" extractor for CLEVR-style renders (docs/vision.md).
#include <cmath>
#include <memory>

#include "vision/descriptors.hpp"
#include "vision/extractor_base.hpp"

namespace curio::vision {
namespace {

/// CLEVR's camera (and curio's copy of it) looks down at about 28 degrees with a 35 mm lens:
/// the horizon lies about 0.38 image heights above the top edge. Camera jitter moves it by
/// a few percent, which the classifier absorbs.
constexpr double kClevrHorizon = -0.384;

class ClevrExtractor final : public BoxFeatureExtractor {
 public:
  std::string name() const override { return "clevr"; }
  std::string version() const override { return "5"; }

 protected:
  void describe(const ops::ColourPlanes& planes, const std::vector<Box>& boxes,
                const std::vector<ops::BoxMasks>& all_masks, int index,
                FeatureWriter& out) const override {
    const ops::BoxMasks& masks = all_masks[index];
    // Colour from the box's centre, where the object is (CLEVR's shapes are convex and
    // fill their box's middle) unless nearer objects hide most of it: then from whatever of
    // the box is visible. Material from the whole box, where highlights and reflections sit.
    desc::WeightedRegion centre{&planes, &masks, ops::central(masks.rect, 0.6), true};
    desc::WeightedRegion whole{&planes, &masks, masks.rect, true};
    if (whole.total() < 4.0) whole.use_foreground = false;
    desc::WeightedRegion colour = centre;
    if (centre.total() < 0.15 * centre.rect.area()) colour = whole;
    if (colour.total() < 4.0) colour.use_foreground = false;

    out.group("color.");
    const double chroma = desc::append_colour(colour, out);
    out.group("color.visible_dominant_");
    desc::append_dominant(whole, out);
    out.group("material.");
    desc::append_material(whole, chroma, out);
    // Micro-texture: mirrored surroundings break a smooth surface into many small edges.
    std::vector<float> lbp;
    ops::append_lbp(ops::resample(planes.L, planes.width, masks.rect, 48), lbp);
    ops::append_lbp(ops::resample(planes.L, planes.width, ops::central(masks.rect, 0.6), 24), lbp);
    for (float& v : lbp) v = std::sqrt(v);
    out.add_all("lbp", lbp, 1.5);
    out.group("shape.");
    // Two gradient layouts: of the lightness (edges, faces, highlights' shapes) on the box
    // resampled to 32 x 32, and of the foreground estimate (the outline alone, blind to
    // reflections) on the box's enclosing square, which keeps the outline's proportions and
    // edge angles: a cube and a 2:1 cuboid seen end-on differ mostly there.
    std::vector<float> hog;
    ops::append_hog(ops::resample(planes.L, planes.width, masks.rect, 32), 8, 9, hog);
    out.add_all("hog", hog, 3.0);
    hog.clear();
    ops::append_hog(ops::resample_local_square(masks.foreground, masks.rect, 32), 8, 9, hog);
    out.add_all("mask_hog", hog, 3.0);
    desc::append_silhouette(masks, out);
    out.group("geometry.");
    desc::append_geometry(boxes[index], planes.width, planes.height, true, kClevrHorizon, out);
    double visible = 0;
    for (float v : masks.visible) visible += v;
    out.add("visible_share", visible / static_cast<double>(masks.visible.size()) * 2.0 - 1.0);
  }
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_clevr_extractor() {
  return std::make_unique<ClevrExtractor>();
}

}  // namespace curio::vision
