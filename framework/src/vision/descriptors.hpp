// SPDX-License-Identifier: MIT
// vision/descriptors.hpp: feature groups built on image_ops, shared by the CLEVR and ARID
// extractors. Each appends a fixed number of values, scaled to be of order one (fixed
// constants, no statistics of any dataset), so a small MLP trains on them directly.
#pragma once

#include <vector>

#include <curio/box.hpp>

#include "vision/feature_writer.hpp"
#include "vision/image_ops.hpp"

namespace curio::vision::desc {

/// Pixels of one region with their weights (object-ness times visibility).
struct WeightedRegion {
  const ops::ColourPlanes* planes = nullptr;
  const ops::BoxMasks* masks = nullptr;
  ops::Rect rect;              ///< inside masks->rect
  bool use_foreground = true;  ///< weight by the foreground estimate (else visibility only)

  float weight(int x, int y) const;
  /// Sum of weights; callers fall back to visibility-only weights below a few pixels.
  double total() const;
};

/// The object's colour: weighted medians of L*, a*, b* over the most chromatic 40% of the
/// region (a robust dominant colour that ignores reflections, highlights and dark sides),
/// its chroma and hue, the region's plain medians, a chroma-weighted hue histogram (12 bins),
/// an a*b* histogram (8 x 8) and an L* histogram (8). Returns the dominant chroma.
double append_colour(const WeightedRegion& region, FeatureWriter& out);

/// Only the dominant colour of append_colour (L*, a*, b*, chroma, hue): 6 values.
void append_dominant(const WeightedRegion& region, FeatureWriter& out);

/// Brightness and chroma distribution of the object: L* and chroma quantiles, highlight
/// shares (near-white and much-brighter-than-median pixels), the share of nearly grey pixels
/// relative to the dominant chroma (metal mirrors the grey floor), L* gradient energy and
/// spreads. `dominant_chroma` comes from append_colour.
void append_material(const WeightedRegion& region, double dominant_chroma, FeatureWriter& out);

/// The silhouette: the foreground estimate resampled to 16 x 16, its row and column
/// profiles, the 8 x 8 map itself and the fill ratio.
void append_silhouette(const ops::BoxMasks& masks, FeatureWriter& out);

/// Box size and position. With `perspective`, also the box's width and height divided by
/// its bottom's distance below the horizon: on a ground plane seen by a tilted pinhole
/// camera, that ratio does not change with distance, so large and small objects separate
/// wherever they stand. `horizon` is the horizon's row as a fraction of the image height
/// (negative: above the image).
void append_geometry(const Box& box, int width, int height, bool perspective, double horizon,
                     FeatureWriter& out);

}  // namespace curio::vision::desc
