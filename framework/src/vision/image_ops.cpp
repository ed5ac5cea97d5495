// SPDX-License-Identifier: MIT
// vision/image_ops.cpp: colour planes, box masks, weighted statistics, HOG and LBP.
#include "vision/image_ops.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace curio::vision::ops {

void colour_planes(const PixelImage& image, ColourPlanes& p) {
  p.width = image.width;
  p.height = image.height;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  p.L.resize(n);
  p.a.resize(n);
  p.b.resize(n);
  p.chroma.resize(n);
  p.hue.resize(n);
  p.value.resize(n);
  p.saturation.resize(n);
  if (n == 0) return;
  // OpenCV's float conversion applies the sRGB transfer curve before the XYZ matrix, so
  // L*a*b* is perceptual for the 8-bit sRGB values renders and photos store.
  cv::Mat bgr8(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.bgr.data()));
  // Per-thread buffers: create() keeps them when the next image has the same size.
  thread_local cv::Mat bgrf, lab;
  bgr8.convertTo(bgrf, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(bgrf, lab, cv::COLOR_BGR2Lab);
  for (int y = 0; y < image.height; ++y) {
    const float* row = lab.ptr<float>(y);
    for (int x = 0; x < image.width; ++x) {
      const size_t i = p.at(x, y);
      p.L[i] = row[3 * x];
      p.a[i] = row[3 * x + 1];
      p.b[i] = row[3 * x + 2];
      p.chroma[i] = std::sqrt(p.a[i] * p.a[i] + p.b[i] * p.b[i]);
      float h = std::atan2(p.b[i], p.a[i]) * static_cast<float>(180.0 / M_PI);
      p.hue[i] = h < 0 ? h + 360.0f : h;
      const uint8_t* px = image.pixel(x, y);
      const int hi = std::max({px[0], px[1], px[2]});
      const int lo = std::min({px[0], px[1], px[2]});
      p.value[i] = static_cast<float>(hi) / 255.0f;
      p.saturation[i] = hi > 0 ? static_cast<float>(hi - lo) / static_cast<float>(hi) : 0.0f;
    }
  }
}

Rect pixel_rect(const Box& box, int width, int height) {
  // Pixel i covers [i, i + 1); it belongs to the box when its centre i + 0.5 is inside.
  Rect r;
  r.x0 = std::clamp(static_cast<int>(std::ceil(box.x1 - 0.5)), 0, width);
  r.x1 = std::clamp(static_cast<int>(std::ceil(box.x2 - 0.5)), 0, width);
  r.y0 = std::clamp(static_cast<int>(std::ceil(box.y1 - 0.5)), 0, height);
  r.y1 = std::clamp(static_cast<int>(std::ceil(box.y2 - 0.5)), 0, height);
  if (r.x1 <= r.x0) {
    r.x0 = std::clamp(static_cast<int>(std::floor(box.center_x())), 0, std::max(0, width - 1));
    r.x1 = r.x0 + 1;
  }
  if (r.y1 <= r.y0) {
    r.y0 = std::clamp(static_cast<int>(std::floor(box.center_y())), 0, std::max(0, height - 1));
    r.y1 = r.y0 + 1;
  }
  return r;
}

Rect central(const Rect& r, double fraction) {
  const int w = std::max(1, static_cast<int>(std::lround(r.width() * fraction)));
  const int h = std::max(1, static_cast<int>(std::lround(r.height() * fraction)));
  Rect c;
  c.x0 = r.x0 + (r.width() - w) / 2;
  c.y0 = r.y0 + (r.height() - h) / 2;
  c.x1 = c.x0 + w;
  c.y1 = c.y0 + h;
  return c;
}

Rect grown(const Rect& r, int margin, int width, int height) {
  return {std::max(0, r.x0 - margin), std::max(0, r.y0 - margin), std::min(width, r.x1 + margin),
          std::min(height, r.y1 + margin)};
}

namespace {

/// Inside the ellipse inscribed in `box` (scaled by `scale` about its centre)?
bool in_ellipse(const Box& box, double scale, double x, double y) {
  const double rx = 0.5 * box.width() * scale, ry = 0.5 * box.height() * scale;
  if (rx <= 0 || ry <= 0) return false;
  const double dx = (x - box.center_x()) / rx, dy = (y - box.center_y()) / ry;
  return dx * dx + dy * dy <= 1.0;
}

/// Least-squares plane L = c0 + c1 x + c2 y through the given samples.
std::array<double, 3> fit_plane(const std::vector<std::array<float, 3>>& s) {
  double m[3][3] = {{0}}, r[3] = {0};
  for (const auto& p : s) {
    const double u[3] = {1.0, p[0], p[1]};
    for (int i = 0; i < 3; ++i) {
      r[i] += u[i] * p[2];
      for (int j = 0; j < 3; ++j) m[i][j] += u[i] * u[j];
    }
  }
  // A ring always spans both axes, but a box at an image corner may leave a thin strip:
  // a small ridge keeps the solve well-posed and falls back to a constant.
  m[1][1] += 1e-3 * (m[0][0] + 1);
  m[2][2] += 1e-3 * (m[0][0] + 1);
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (std::abs(det) < 1e-9) return {m[0][0] > 0 ? r[0] / m[0][0] : 50.0, 0.0, 0.0};
  auto solve = [&](int col) {
    double a[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] = j == col ? r[i] : m[i][j];
    return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
            a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
            a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])) /
           det;
  };
  return {solve(0), solve(1), solve(2)};
}

float median_of(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

}  // namespace

namespace {

/// Floor model and foreground weights of box `index` (visibility all ones).
BoxMasks floor_masks(const ColourPlanes& planes, const std::vector<Box>& boxes, int index) {
  const Box& box = boxes[index];
  BoxMasks m;
  m.rect = pixel_rect(box, planes.width, planes.height);
  const Rect& r = m.rect;
  const size_t n = static_cast<size_t>(r.area());
  m.foreground.assign(n, 0.0f);
  m.visible.assign(n, 1.0f);

  // Floor model from a ring around the box, skipping pixels that other objects probably
  // cover (their inscribed ellipses); when that leaves too little, the whole ring.
  const int margin =
      std::clamp(static_cast<int>(std::lround(0.12 * std::min(r.width(), r.height()))), 2, 8);
  const Rect ring = grown(r, margin, planes.width, planes.height);
  std::vector<std::array<float, 3>> samples, all_samples;
  std::vector<float> ring_a, ring_b, all_a, all_b;
  for (int y = ring.y0; y < ring.y1; ++y)
    for (int x = ring.x0; x < ring.x1; ++x) {
      if (r.contains(x, y)) continue;
      const size_t i = planes.at(x, y);
      const std::array<float, 3> s{static_cast<float>(x - r.x0 - 0.5 * r.width()),
                                   static_cast<float>(y - r.y0 - 0.5 * r.height()), planes.L[i]};
      all_samples.push_back(s);
      all_a.push_back(planes.a[i]);
      all_b.push_back(planes.b[i]);
      bool covered = false;
      for (size_t j = 0; j < boxes.size() && !covered; ++j)
        covered = static_cast<int>(j) != index && in_ellipse(boxes[j], 1.05, x + 0.5, y + 0.5);
      if (covered) continue;
      samples.push_back(s);
      ring_a.push_back(planes.a[i]);
      ring_b.push_back(planes.b[i]);
    }
  if (samples.size() < 24) {
    samples.swap(all_samples);
    ring_a.swap(all_a);
    ring_b.swap(all_b);
  }
  std::array<double, 3> plane{50.0, 0.0, 0.0};
  if (!samples.empty()) {
    plane = fit_plane(samples);
    // One trimming pass: shadows and neighbouring objects are outliers of a smooth floor.
    std::vector<float> residual(samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
      residual[i] =
          std::abs(samples[i][2] - static_cast<float>(plane[0] + plane[1] * samples[i][0] +
                                                      plane[2] * samples[i][1]));
    const float cut = std::max(1.5f, 2.5f * median_of(residual));
    std::vector<std::array<float, 3>> kept;
    for (size_t i = 0; i < samples.size(); ++i)
      if (residual[i] <= cut) kept.push_back(samples[i]);
    if (kept.size() >= 8) plane = fit_plane(kept);
  }
  m.background_L = static_cast<float>(plane[0]);
  m.background_a = median_of(ring_a);
  m.background_b = median_of(ring_b);

  // Foreground weight ramps from 0 at colour distance 4 to 1 at distance 12 (CIE76 units):
  // the floor's noise and gentle shading stay below, every palette colour is far above.
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = planes.at(x, y);
      const double floor_L = plane[0] + plane[1] * (x - r.x0 - 0.5 * r.width()) +
                             plane[2] * (y - r.y0 - 0.5 * r.height());
      const double dL = planes.L[i] - floor_L, da = planes.a[i] - m.background_a,
                   db = planes.b[i] - m.background_b;
      const double d = std::sqrt(dL * dL + da * da + db * db);
      m.foreground[m.at(x, y)] = static_cast<float>(std::clamp((d - 4.0) / 8.0, 0.0, 1.0));
    }
  return m;
}

/// Lowers `m.visible` where the nearer object `near` (box `near_box`) probably covers it.
void hide_behind(const ColourPlanes& planes, BoxMasks& m, const Box& near_box,
                 const BoxMasks& near) {
  const Rect& r = m.rect;
  const Rect& o = near.rect;
  const int x0 = std::max(r.x0, o.x0), x1 = std::min(r.x1, o.x1);
  const int y0 = std::max(r.y0, o.y0), y1 = std::min(r.y1, o.y1);
  const DominantColour& c = near.colour;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t i = planes.at(x, y);
      const double da = planes.a[i] - c.a, db = planes.b[i] - c.b, dL = planes.L[i] - c.L;
      // L* counts half: the nearer object's own shading spans a wide range of lightness.
      const double d = std::sqrt(da * da + db * db + 0.25 * dL * dL);
      double hidden = std::clamp((18.0 - d) / 8.0, 0.0, 1.0) * near.foreground[near.at(x, y)];
      if (in_ellipse(near_box, 0.7, x + 0.5, y + 0.5)) hidden = 1.0;
      m.visible[m.at(x, y)] *= static_cast<float>(1.0 - hidden);
    }
}

}  // namespace

DominantColour dominant_colour(const ColourPlanes& planes, const BoxMasks& masks,
                               const Rect& region, bool use_foreground) {
  WeightedSample chroma = chroma_sample();
  DominantColour out;
  auto weight = [&](int x, int y) {
    return use_foreground ? masks.weight(x, y) : masks.visible[masks.at(x, y)];
  };
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) {
      const float w = weight(x, y);
      chroma.add(planes.chroma[planes.at(x, y)], w);
      out.weight += std::max(0.0f, w);
    }
  if (chroma.empty()) return out;
  const double cut = chroma.quantile(0.6, 0.0);
  WeightedSample L = lightness_sample(), a = opponent_sample(), b = opponent_sample();
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) {
      const size_t i = planes.at(x, y);
      if (planes.chroma[i] < cut) continue;
      const float w = weight(x, y);
      L.add(planes.L[i], w);
      a.add(planes.a[i], w);
      b.add(planes.b[i], w);
    }
  out.L = static_cast<float>(L.quantile(0.5, 50.0));
  out.a = static_cast<float>(a.quantile(0.5, 0.0));
  out.b = static_cast<float>(b.quantile(0.5, 0.0));
  return out;
}

std::vector<BoxMasks> image_masks(const ColourPlanes& planes, const std::vector<Box>& boxes) {
  std::vector<BoxMasks> masks;
  masks.reserve(boxes.size());
  for (size_t k = 0; k < boxes.size(); ++k)
    masks.push_back(floor_masks(planes, boxes, static_cast<int>(k)));
  // Nearest first (largest box bottom), so that every occluder's colour is final before the
  // objects behind it use it. Ties keep box order.
  std::vector<int> order(boxes.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int p, int q) { return boxes[p].y2 > boxes[q].y2; });
  for (size_t oi = 0; oi < order.size(); ++oi) {
    const int k = order[oi];
    BoxMasks& m = masks[k];
    for (size_t oj = 0; oj < oi; ++oj) {
      const int j = order[oj];
      if (boxes[j].y2 <= boxes[k].y2) continue;  // same bottom: side by side, not in front
      hide_behind(planes, m, boxes[j], masks[j]);
    }
    const Rect c = central(m.rect, 0.6);
    double seen = 0;
    for (int y = c.y0; y < c.y1; ++y)
      for (int x = c.x0; x < c.x1; ++x) seen += m.visible[m.at(x, y)];
    if (seen < 0.05 * c.area()) {
      // Nothing left to describe: better the occluder's pixels than none.
      std::fill(m.visible.begin(), m.visible.end(), 1.0f);
      m.occlusion_ignored = true;
    }
    m.colour = dominant_colour(planes, m, c, true);
    if (m.colour.weight < 4.0) m.colour = dominant_colour(planes, m, c, false);
  }
  return masks;
}

double WeightedSample::quantile(double q, double fallback) const {
  if (empty()) return fallback;
  const double target = std::clamp(q, 0.0, 1.0) * total_;
  double cum = 0;
  for (size_t b = 0; b < hist_.size(); ++b) {
    const double w = hist_[b];
    if (w > 0 && cum + w >= target) {
      const double frac = std::clamp((target - cum) / w, 0.0, 1.0);
      return lo_ + (static_cast<double>(b) + frac) * width_;
    }
    cum += w;
  }
  return lo_ + static_cast<double>(hist_.size()) * width_;
}

namespace {

Patch resize_mat(const cv::Mat& src, int size) {
  cv::Mat dst;
  // Area averaging when shrinking (no aliasing), bilinear when enlarging small boxes.
  const int interp = (src.cols >= size && src.rows >= size) ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::resize(src, dst, cv::Size(size, size), 0, 0, interp);
  Patch p;
  p.width = p.height = size;
  p.v.resize(static_cast<size_t>(size) * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) p.v[static_cast<size_t>(y) * size + x] = dst.at<float>(y, x);
  return p;
}

}  // namespace

Patch resample(const std::vector<float>& plane, int plane_width, const Rect& rect, int size) {
  const int plane_height = static_cast<int>(plane.size() / std::max(1, plane_width));
  cv::Mat whole(plane_height, plane_width, CV_32F, const_cast<float*>(plane.data()));
  return resize_mat(whole(cv::Rect(rect.x0, rect.y0, rect.width(), rect.height())), size);
}

Patch resample_local(const std::vector<float>& local, const Rect& rect, int size) {
  cv::Mat m(rect.height(), rect.width(), CV_32F, const_cast<float*>(local.data()));
  return resize_mat(m, size);
}

namespace {

/// The square of side max(w, h) around `rect`, in the coordinates of `rect`'s frame.
cv::Rect square_around(const Rect& rect) {
  const int side = std::max(rect.width(), rect.height());
  return cv::Rect(rect.x0 - (side - rect.width()) / 2, rect.y0 - (side - rect.height()) / 2, side,
                  side);
}

}  // namespace

Patch resample_square(const std::vector<float>& plane, int plane_width, const Rect& rect,
                      int size) {
  const int plane_height = static_cast<int>(plane.size() / std::max(1, plane_width));
  cv::Mat whole(plane_height, plane_width, CV_32F, const_cast<float*>(plane.data()));
  const cv::Rect sq = square_around(rect);
  const cv::Rect inside = sq & cv::Rect(0, 0, plane_width, plane_height);
  cv::Mat padded;
  cv::copyMakeBorder(whole(inside), padded, inside.y - sq.y,
                     sq.y + sq.height - inside.y - inside.height, inside.x - sq.x,
                     sq.x + sq.width - inside.x - inside.width, cv::BORDER_REPLICATE);
  return resize_mat(padded, size);
}

Patch resample_local_square(const std::vector<float>& local, const Rect& rect, int size) {
  cv::Mat m(rect.height(), rect.width(), CV_32F, const_cast<float*>(local.data()));
  const cv::Rect sq = square_around(rect);
  cv::Mat padded;
  cv::copyMakeBorder(m, padded, rect.y0 - sq.y, sq.y + sq.height - rect.y1, rect.x0 - sq.x,
                     sq.x + sq.width - rect.x1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return resize_mat(padded, size);
}

void append_hog(const Patch& patch, int cell, int bins, std::vector<float>& out) {
  const int cx = patch.width / cell, cy = patch.height / cell;
  std::vector<float> hist(static_cast<size_t>(cx) * cy * bins, 0.0f);
  const float bin_width = 180.0f / static_cast<float>(bins);
  for (int y = 0; y < cy * cell; ++y)
    for (int x = 0; x < cx * cell; ++x) {
      const float gx =
          patch.at(std::min(x + 1, patch.width - 1), y) - patch.at(std::max(x - 1, 0), y);
      const float gy =
          patch.at(x, std::min(y + 1, patch.height - 1)) - patch.at(x, std::max(y - 1, 0));
      const float mag = std::sqrt(gx * gx + gy * gy);
      if (mag <= 0) continue;
      float angle = std::atan2(gy, gx) * static_cast<float>(180.0 / M_PI);
      if (angle < 0) angle += 180.0f;
      if (angle >= 180.0f) angle -= 180.0f;
      const float pos = angle / bin_width - 0.5f;
      const int b0 = static_cast<int>(std::floor(pos));
      const float frac = pos - static_cast<float>(b0);
      float* h = &hist[(static_cast<size_t>(y / cell) * cx + x / cell) * bins];
      h[(b0 + bins) % bins] += mag * (1.0f - frac);
      h[(b0 + 1) % bins] += mag * frac;
    }
  std::vector<float> block(static_cast<size_t>(4) * bins);
  for (int by = 0; by + 1 < cy; ++by)
    for (int bx = 0; bx + 1 < cx; ++bx) {
      size_t k = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const float* h = &hist[(static_cast<size_t>(by + dy) * cx + bx + dx) * bins];
          for (int b = 0; b < bins; ++b) block[k++] = h[b];
        }
      // L2-Hys: normalise, clip at 0.2 so one strong edge cannot dominate, normalise again.
      for (int pass = 0; pass < 2; ++pass) {
        double ss = 0;
        for (float v : block) ss += static_cast<double>(v) * v;
        const float inv = static_cast<float>(1.0 / std::sqrt(ss + 1e-6));
        for (float& v : block) v = pass == 0 ? std::min(v * inv, 0.2f) : v * inv;
      }
      out.insert(out.end(), block.begin(), block.end());
    }
}

namespace {

/// Maps each 8-bit LBP code to its uniform-pattern bin (0..57) or 58 for non-uniform codes.
std::array<uint8_t, 256> uniform_lbp_table() {
  std::array<uint8_t, 256> table{};
  int next = 0;
  for (int code = 0; code < 256; ++code) {
    int transitions = 0;
    for (int bit = 0; bit < 8; ++bit)
      transitions += ((code >> bit) & 1) != ((code >> ((bit + 1) % 8)) & 1);
    table[code] = static_cast<uint8_t>(transitions <= 2 ? next++ : 58);
  }
  return table;
}

}  // namespace

void append_lbp(const Patch& patch, std::vector<float>& out) {
  static const std::array<uint8_t, 256> table = uniform_lbp_table();
  static const int dx[8] = {-1, 0, 1, 1, 1, 0, -1, -1};
  static const int dy[8] = {-1, -1, -1, 0, 1, 1, 1, 0};
  std::array<float, 59> hist{};
  int count = 0;
  for (int y = 1; y + 1 < patch.height; ++y)
    for (int x = 1; x + 1 < patch.width; ++x) {
      const float c = patch.at(x, y);
      int code = 0;
      // A small tolerance keeps flat regions (sensor noise, JPEG blocks) in one code.
      for (int k = 0; k < 8; ++k) code |= (patch.at(x + dx[k], y + dy[k]) >= c + 0.5f) << k;
      hist[table[code]] += 1.0f;
      ++count;
    }
  for (float v : hist) out.push_back(count > 0 ? v / static_cast<float>(count) : 0.0f);
}

void add_circular(std::vector<float>& hist, float angle, float weight) {
  const int bins = static_cast<int>(hist.size());
  const float pos = angle / (360.0f / static_cast<float>(bins)) - 0.5f;
  const int b0 = static_cast<int>(std::floor(pos));
  const float frac = pos - static_cast<float>(b0);
  hist[((b0 % bins) + bins) % bins] += weight * (1.0f - frac);
  hist[(((b0 + 1) % bins) + bins) % bins] += weight * frac;
}

void add_linear(float* hist, int bins, float lo, float hi, float value, float weight) {
  float pos = (value - lo) / (hi - lo) * static_cast<float>(bins) - 0.5f;
  pos = std::clamp(pos, 0.0f, static_cast<float>(bins - 1));
  const int b0 = std::min(static_cast<int>(pos), bins - 1);
  const float frac = pos - static_cast<float>(b0);
  hist[b0] += weight * (1.0f - frac);
  if (b0 + 1 < bins) hist[b0 + 1] += weight * frac;
}

}  // namespace curio::vision::ops
