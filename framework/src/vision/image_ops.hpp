// SPDX-License-Identifier: MIT
// vision/image_ops.hpp: the pixel-level building blocks both feature extractors share
// (colour planes, box geometry, foreground estimate, weighted statistics, HOG, LBP).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <curio/box.hpp>
#include <curio/vision/features.hpp>

namespace curio::vision::ops {

/// Per-pixel colour planes of a whole image, computed once per image and shared by its boxes.
/// L in [0, 100], a and b roughly [-100, 100] (CIE L*a*b*, D65, from sRGB), chroma and hue
/// (degrees in [0, 360)) of (a, b), and HSV's value and saturation in [0, 1].
struct ColourPlanes {
  int width = 0;
  int height = 0;
  std::vector<float> L, a, b, chroma, hue, value, saturation;

  size_t at(int x, int y) const { return static_cast<size_t>(y) * width + x; }
};
/// Fills `out` (its buffers are reused when the size repeats, so a thread that keeps one
/// ColourPlanes allocates nothing per image).
void colour_planes(const PixelImage& image, ColourPlanes& out);

/// An integer pixel rectangle [x0, x1) x [y0, y1).
struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  int area() const { return width() * height(); }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};
/// The pixels a box covers (a pixel belongs when its centre is inside), clipped to the image,
/// never empty: a degenerate box becomes the one pixel nearest its centre.
Rect pixel_rect(const Box& box, int width, int height);
/// `r` shrunk about its centre to `fraction` of its width and height (at least one pixel).
Rect central(const Rect& r, double fraction);
/// `r` grown by `margin` pixels on every side, clipped to the image.
Rect grown(const Rect& r, int margin, int width, int height);

/// A robust estimate of an object's own colour: weighted medians of L*, a*, b* over the most
/// chromatic 40% (by weight) of a region's pixels. Shading moves L* and chroma together, and
/// reflections and highlights pull towards grey, so the most chromatic pixels are the
/// object's colour under direct light.
struct DominantColour {
  float L = 50.0f, a = 0.0f, b = 0.0f;
  double weight = 0.0;  ///< total weight of the region's pixels
  float chroma() const { return std::sqrt(a * a + b * b); }
};

/// Per-pixel weights over a box's rectangle (row-major, rect.width() x rect.height()).
struct BoxMasks {
  Rect rect;
  std::vector<float> foreground;  ///< 0..1: how unlike the estimated floor the pixel is
  std::vector<float> visible;     ///< 0..1: 0 where a nearer object probably covers it
  float background_L = 0, background_a = 0, background_b = 0;  ///< floor colour at the centre
  bool occlusion_ignored = false;  ///< nearer objects seemed to cover nearly everything
  DominantColour colour;           ///< of the visible foreground of the central 60%
  size_t at(int x, int y) const {
    return static_cast<size_t>(y - rect.y0) * rect.width() + (x - rect.x0);
  }
  float weight(int x, int y) const { return foreground[at(x, y)] * visible[at(x, y)]; }
};

/// The dominant colour of `region` (inside masks.rect), pixels weighted by foreground times
/// visibility, or by visibility alone when `use_foreground` is false.
DominantColour dominant_colour(const ColourPlanes& planes, const BoxMasks& masks,
                               const Rect& region, bool use_foreground);

/// Foreground and visibility weights of every box of an image (in box order).
///
/// Foreground: the floor is modelled from a ring of pixels around the box as
/// L = c0 + c1 x + c2 y (least squares, trimmed once) with a constant a*, b*; a pixel is
/// foreground by its colour distance to that model.
///
/// Visibility: an object whose box bottom is lower in the image is nearer the camera (a
/// ground plane seen from above), so boxes are processed nearest first. Inside a nearer
/// box, a pixel is hidden when its colour is close to that nearer object's dominant colour
/// (when both have the same colour, hiding it does no harm to colour features), and in any
/// case inside the central part of the nearer box's inscribed ellipse.
std::vector<BoxMasks> image_masks(const ColourPlanes& planes, const std::vector<Box>& boxes);

/// A weighted sample of one bounded scalar, kept as a fine histogram over [lo, hi) (values
/// outside are clamped): quantiles cost O(bins) instead of a sort, and are exact to half a
/// bin. Mean and standard deviation are exact (running sums).
class WeightedSample {
 public:
  WeightedSample(float lo, float hi, int bins)
      : lo_(lo), width_((hi - lo) / static_cast<float>(bins)), hist_(static_cast<size_t>(bins)) {}
  void add(float value, float weight) {
    if (!(weight > 0)) return;
    const int bins = static_cast<int>(hist_.size());
    const int b = std::clamp(static_cast<int>((value - lo_) / width_), 0, bins - 1);
    hist_[static_cast<size_t>(b)] += weight;
    total_ += weight;
    sum_ += static_cast<double>(weight) * value;
    sum2_ += static_cast<double>(weight) * value * value;
  }
  bool empty() const { return total_ <= 0; }
  double total_weight() const { return total_; }
  /// The q-quantile (q in [0, 1]), interpolated inside its bin; `fallback` when empty.
  double quantile(double q, double fallback = 0.0) const;
  double mean(double fallback = 0.0) const { return empty() ? fallback : sum_ / total_; }
  double stddev() const {
    if (empty()) return 0.0;
    const double m = sum_ / total_;
    return std::sqrt(std::max(0.0, sum2_ / total_ - m * m));
  }

 private:
  float lo_, width_;
  std::vector<double> hist_;
  double total_ = 0, sum_ = 0, sum2_ = 0;
};

/// Histogram ranges of the planes: L* (0.25 units), a* and b* (0.5), chroma (0.5) and L*
/// gradient magnitude (0.5).
inline WeightedSample lightness_sample() { return WeightedSample(0.0f, 100.0f, 400); }
inline WeightedSample opponent_sample() { return WeightedSample(-128.0f, 128.0f, 512); }
inline WeightedSample chroma_sample() { return WeightedSample(0.0f, 182.0f, 364); }
inline WeightedSample gradient_sample() { return WeightedSample(0.0f, 200.0f, 400); }

/// A grey-level patch (row-major floats) resampled from a rectangle of a plane.
struct Patch {
  int width = 0, height = 0;
  std::vector<float> v;
  float at(int x, int y) const { return v[static_cast<size_t>(y) * width + x]; }
};
/// Area-averaged resampling of plane[rect] (plane is planes.width wide) to size x size.
Patch resample(const std::vector<float>& plane, int plane_width, const Rect& rect, int size);
/// The same for a box-local weight map (BoxMasks layout).
Patch resample_local(const std::vector<float>& local, const Rect& rect, int size);
/// The square of side max(width, height) centred on `rect`, resampled to size x size, so
/// that angles and proportions inside the box survive (a plain resample squashes a wide
/// box). Pixels beyond the image repeat its border.
Patch resample_square(const std::vector<float>& plane, int plane_width, const Rect& rect, int size);
/// The same for a box-local weight map, zero outside the box.
Patch resample_local_square(const std::vector<float>& local, const Rect& rect, int size);

/// Dalal-Triggs HOG of a patch: unsigned gradients in `bins` orientation bins (linear
/// interpolation between bins), cells of `cell` pixels, 2 x 2-cell blocks with one-cell
/// stride, L2-Hys normalised. Appends ((W/cell - 1) * (H/cell - 1) * 4 * bins) values.
void append_hog(const Patch& patch, int cell, int bins, std::vector<float>& out);

/// Uniform local binary patterns (8 neighbours, radius 1) of a patch: 58 uniform codes plus
/// one bin for all others, normalised to sum 1. Appends 59 values.
void append_lbp(const Patch& patch, std::vector<float>& out);

/// Adds `weight` to a circular histogram of `bins` bins over [0, 360) at `angle` degrees,
/// split linearly between the two nearest bin centres.
void add_circular(std::vector<float>& hist, float angle, float weight);
/// Adds `weight` to a linear histogram over [lo, hi) at `value` (clamped), split linearly.
void add_linear(float* hist, int bins, float lo, float hi, float value, float weight);

}  // namespace curio::vision::ops
