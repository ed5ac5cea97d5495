// SPDX-License-Identifier: MIT
// vision/descriptors.cpp: colour, material, silhouette and geometry feature groups.
#include "vision/descriptors.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace curio::vision::desc {

float WeightedRegion::weight(int x, int y) const {
  return use_foreground ? masks->weight(x, y) : masks->visible[masks->at(x, y)];
}

double WeightedRegion::total() const {
  double t = 0;
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) t += weight(x, y);
  return t;
}

double append_colour(const WeightedRegion& region, FeatureWriter& out) {
  const ops::ColourPlanes& p = *region.planes;
  const ops::Rect& r = region.rect;
  ops::WeightedSample chroma = ops::chroma_sample(), L = ops::lightness_sample(),
                      a = ops::opponent_sample(), b = ops::opponent_sample();
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const float w = region.weight(x, y);
      const size_t i = p.at(x, y);
      chroma.add(p.chroma[i], w);
      L.add(p.L[i], w);
      a.add(p.a[i], w);
      b.add(p.b[i], w);
    }
  // The dominant colour (image_ops.hpp): medians over the 40% most chromatic weight.
  const ops::DominantColour dom = ops::dominant_colour(p, *region.masks, r, region.use_foreground);
  const double dl = dom.L, da = dom.a, db = dom.b;
  const double dc = std::sqrt(da * da + db * db);
  out.add("dominant_L", (dl - 50.0) / 25.0);
  out.add("dominant_a", da / 30.0);
  out.add("dominant_b", db / 30.0);
  out.add("dominant_chroma", dc / 30.0);
  // Hue as a unit vector faded in with chroma: the angle of a grey is noise.
  const double fade = std::min(dc / 15.0, 1.0) / std::max(dc, 1e-6);
  out.add("dominant_hue_cos", da * fade);
  out.add("dominant_hue_sin", db * fade);
  out.add("median_L", (L.quantile(0.5, 50.0) - 50.0) / 25.0);
  out.add("median_a", a.quantile(0.5, 0.0) / 30.0);
  out.add("median_b", b.quantile(0.5, 0.0) / 30.0);
  out.add("median_chroma", chroma.quantile(0.5, 0.0) / 30.0);

  std::vector<float> hue(12, 0.0f);
  std::array<float, 64> ab{};
  std::array<float, 8> lh{};
  double total = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const float w = region.weight(x, y);
      if (w <= 0) continue;
      const size_t i = p.at(x, y);
      total += w;
      ops::add_circular(hue, p.hue[i], w * std::min(p.chroma[i] / 25.0f, 1.0f));
      std::array<float, 8> row{};
      ops::add_linear(row.data(), 8, -60.0f, 60.0f, p.a[i], w);
      std::array<float, 8> col{};
      ops::add_linear(col.data(), 8, -60.0f, 60.0f, p.b[i], 1.0f);
      for (int u = 0; u < 8; ++u)
        if (row[u] > 0)
          for (int v = 0; v < 8; ++v) ab[u * 8 + v] += row[u] * col[v];
      ops::add_linear(lh.data(), 8, 0.0f, 100.0f, p.L[i], w);
    }
  const float inv = total > 0 ? static_cast<float>(1.0 / total) : 0.0f;
  for (float& v : hue) v *= inv;
  // Square roots (Hellinger) so that small but telling shares are not drowned by big ones.
  for (float& v : ab) v = std::sqrt(v * inv);
  for (float& v : lh) v = std::sqrt(v * inv);
  out.add_all("hue_hist", hue, 2.0);
  out.add_all("ab_hist", ab.data(), ab.size());
  out.add_all("L_hist", lh.data(), lh.size());
  return dc;
}

void append_material(const WeightedRegion& region, double dominant_chroma, FeatureWriter& out) {
  const ops::ColourPlanes& p = *region.planes;
  const ops::Rect& r = region.rect;
  ops::WeightedSample L = ops::lightness_sample(), C = ops::chroma_sample(),
                      grad = ops::gradient_sample();
  double total = 0, white = 0, grey = 0;
  const double grey_cut = std::max(4.0, 0.4 * dominant_chroma);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const float w = region.weight(x, y);
      if (w <= 0) continue;
      const size_t i = p.at(x, y);
      total += w;
      L.add(p.L[i], w);
      C.add(p.chroma[i], w);
      if (p.value[i] > 0.9f && p.saturation[i] < 0.3f) white += w;
      if (p.chroma[i] < grey_cut) grey += w;
      // Gradients only between object pixels: the silhouette edge is shape, not material.
      if (x + 1 < r.x1 && y + 1 < r.y1 && x > r.x0 && y > r.y0) {
        const float wn = std::min({region.weight(x + 1, y), region.weight(x - 1, y),
                                   region.weight(x, y + 1), region.weight(x, y - 1)});
        if (wn > 0.5f) {
          const float gx = p.L[p.at(x + 1, y)] - p.L[p.at(x - 1, y)];
          const float gy = p.L[p.at(x, y + 1)] - p.L[p.at(x, y - 1)];
          grad.add(std::sqrt(gx * gx + gy * gy), w * wn);
        }
      }
    }
  const double inv = total > 0 ? 1.0 / total : 0.0;
  const double median = L.quantile(0.5, 50.0);
  static const char* const lq_names[] = {"L_q02", "L_q10", "L_q25", "L_q50",
                                         "L_q75", "L_q90", "L_q98"};
  static const double lq[] = {0.02, 0.10, 0.25, 0.50, 0.75, 0.90, 0.98};
  double lvals[7];
  for (int k = 0; k < 7; ++k) {
    lvals[k] = L.quantile(lq[k], 50.0);
    out.add(lq_names[k], (lvals[k] - 50.0) / 25.0);
  }
  out.add("L_top_spread", (lvals[6] - median) / 25.0);
  out.add("L_bottom_spread", (median - lvals[0]) / 25.0);
  out.add("L_std", L.stddev() / 15.0);
  out.add("chroma_q10", C.quantile(0.1, 0.0) / 30.0);
  out.add("chroma_q50", C.quantile(0.5, 0.0) / 30.0);
  out.add("chroma_q90", C.quantile(0.9, 0.0) / 30.0);
  out.add("chroma_std", C.stddev() / 15.0);
  out.add("white_share", std::sqrt(white * inv) * 3.0);
  out.add("grey_share", grey * inv * 2.0);
  // Much brighter than the object's median: specular highlights and mirrored light.
  double bright = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const float w = region.weight(x, y);
      if (w > 0 && p.L[p.at(x, y)] > median + 20.0) bright += w;
    }
  out.add("bright_share", std::sqrt(bright * inv) * 3.0);
  out.add("gradient_mean", grad.mean(0.0) / 8.0);
  out.add("gradient_q50", grad.quantile(0.5, 0.0) / 8.0);
  out.add("gradient_q90", grad.quantile(0.9, 0.0) / 15.0);
}

void append_dominant(const WeightedRegion& region, FeatureWriter& out) {
  const ops::DominantColour dom =
      ops::dominant_colour(*region.planes, *region.masks, region.rect, region.use_foreground);
  const double dc = dom.chroma();
  const double fade = std::min(dc / 15.0, 1.0) / std::max(dc, 1e-6);
  out.add("L", (dom.L - 50.0) / 25.0);
  out.add("a", dom.a / 30.0);
  out.add("b", dom.b / 30.0);
  out.add("chroma", dc / 30.0);
  out.add("hue_cos", dom.a * fade);
  out.add("hue_sin", dom.b * fade);
}

void append_silhouette(const ops::BoxMasks& masks, FeatureWriter& out) {
  const ops::Patch s = ops::resample_local(masks.foreground, masks.rect, 16);
  std::array<float, 16> rows{}, cols{};
  std::array<float, 64> coarse{};
  double fill = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const float v = s.at(x, y);
      rows[y] += v / 16.0f;
      cols[x] += v / 16.0f;
      coarse[(y / 2) * 8 + x / 2] += v / 4.0f;
      fill += v;
    }
  out.add("fill", fill / 256.0 * 2.0 - 1.0);
  out.add_all("row_profile", rows.data(), rows.size(), 2.0);
  out.add_all("column_profile", cols.data(), cols.size(), 2.0);
  out.add_all("map8", coarse.data(), coarse.size(), 1.5);
}

void append_geometry(const Box& box, int width, int height, bool perspective, double horizon,
                     FeatureWriter& out) {
  const double H = std::max(1, height), W = std::max(1, width);
  const double w = std::max(1.0, box.width()), h = std::max(1.0, box.height());
  out.add("center_x", box.center_x() / W * 2.0 - 1.0);
  out.add("center_y", box.center_y() / H * 2.0 - 1.0);
  out.add("bottom", box.y2 / H * 2.0 - 1.0);
  out.add("top", box.y1 / H * 2.0 - 1.0);
  out.add("log_width", std::log(w / H) + 2.0);
  out.add("log_height", std::log(h / H) + 2.0);
  out.add("log_aspect", std::log(w / h) * 2.0);
  if (perspective) {
    // Distance of the box bottom below the horizon, in image heights: proportional to the
    // inverse depth of the object's contact point on the ground. The logs get a larger
    // scale than other features: they carry the size concept almost alone, and with the
    // paper's small learning rate a head finds a strong input sooner.
    const double below = std::max(0.05, box.y2 / H - horizon);
    out.add("log_width_over_depth", (std::log(w / H / below) + 1.6) * 4.0);
    out.add("log_height_over_depth", (std::log(h / H / below) + 1.6) * 4.0);
    out.add("width_over_depth", w / H / below * 3.0);
    out.add("height_over_depth", h / H / below * 3.0);
  }
  out.add("touches_left", box.x1 <= 0.5 ? 1.0 : 0.0);
  out.add("touches_right", box.x2 >= W - 0.5 ? 1.0 : 0.0);
  out.add("touches_top", box.y1 <= 0.5 ? 1.0 : 0.0);
  out.add("touches_bottom", box.y2 >= H - 0.5 ? 1.0 : 0.0);
}

}  // namespace curio::vision::desc
