// SPDX-License-Identifier: MIT
// curio/engine/results/plot.hpp: line charts with confidence bands, as SVG text and PNG images.
#pragma once

#include <string>
#include <vector>

namespace curio {

/// One curve; `lo`/`hi` (optional, same length as y) draw a shaded band.
struct Series {
  std::string label;
  std::vector<double> x, y, lo, hi;
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  double y_min = 0.0, y_max = 1.0;
  std::string footnote;  ///< e.g. "mean ± 95% CI over 12 folds"
};

/// The chart as a standalone SVG document, 420 user units high and 640 wide, wider when the
/// legend's labels need it (the plot area keeps its width).
std::string chart_svg(const Chart& chart);
/// The chart rendered to PNG bytes (1280 x 840 pixels).
std::string chart_png(const Chart& chart);

}  // namespace curio
