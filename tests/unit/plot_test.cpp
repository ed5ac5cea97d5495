// SPDX-License-Identifier: MIT
// Line charts (curio/engine/results/plot.hpp): every series of a chart of twelve is drawn in a
// style of its own, in the SVG and in the PNG alike.
#include <curio/engine/results/plot.hpp>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <utility>
#include <vector>

namespace curio {
namespace {

Chart chart_of(int n) {
  Chart c;
  c.title = "recall";
  c.x_label = "round";
  c.y_label = "R";
  for (int i = 0; i < n; ++i) {
    Series s;
    s.label = "policy " + std::to_string(i);
    for (int x = 0; x <= 50; ++x) {
      s.x.push_back(x);
      s.y.push_back(0.05 + 0.07 * i + 0.002 * x);
    }
    c.series.push_back(s);
  }
  return c;
}

// (stroke, dasharray) of each data polyline, in document order.
std::vector<std::pair<std::string, std::string>> line_styles(const std::string& svg) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::regex line(
      "<polyline [^>]*stroke=\"([^\"]+)\" stroke-width=\"2\"(?: stroke-dasharray=\"([^\"]+)\")?");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator();
       ++it)
    out.emplace_back((*it)[1].str(), (*it)[2].str());
  return out;
}

TEST(Plot, TwelveSeriesHaveTwelveStylesInTheSvg) {
  const auto styles = line_styles(chart_svg(chart_of(12)));
  ASSERT_EQ(styles.size(), 12u);
  const std::set<std::pair<std::string, std::string>> distinct(styles.begin(), styles.end());
  EXPECT_EQ(distinct.size(), 12u);
  // The first eight are solid, as charts of eight or fewer always were.
  for (int i = 0; i < 8; ++i) EXPECT_EQ(styles[i].second, "") << i;
  EXPECT_EQ(styles[8].first, styles[0].first);
  EXPECT_NE(styles[8].second, "");
}

TEST(Plot, TheLegendShowsEachSeriesInItsOwnStyle) {
  const std::string svg = chart_svg(chart_of(9));
  const std::regex legend(
      "<line [^>]*stroke=\"([^\"]+)\" stroke-width=\"3\"( stroke-dasharray=\"[^\"]+\")?/>");
  std::vector<std::string> dashes;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), legend); it != std::sregex_iterator();
       ++it)
    dashes.push_back((*it)[2].str());
  ASSERT_EQ(dashes.size(), 9u);
  EXPECT_EQ(dashes[0], "");
  EXPECT_NE(dashes[8], "");
}

// The PNG's ninth series (the first colour again) is dashed: along its line there are
// background pixels between pixels of its colour, where the first series has none.
TEST(Plot, TheNinthSeriesIsDashedInThePng) {
  Chart c = chart_of(9);
  for (int i = 1; i < 8; ++i) c.series[i].y.assign(c.series[i].x.size(), 0.99);  // out of the way
  c.series[0].y.assign(c.series[0].x.size(), 0.2);
  c.series[8].y.assign(c.series[8].x.size(), 0.6);
  const std::string png = chart_png(c);
  const cv::Mat img = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // Plot area: x from 64 to the legend, y = 420 - 56 - v * (420 - 40 - 56), 2 pixels a unit.
  auto row_of = [](double v) { return static_cast<int>((420 - 56 - v * (420 - 40 - 56)) * 2); };
  auto runs = [&](int row) {
    int changes = 0;
    bool prev = false;
    for (int x = 64 * 2 + 10; x < 400 * 2; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(row, x);
      const bool blue = p[0] > 150 && p[2] < 80;  // Okabe-Ito blue, BGR (178, 114, 0)
      if (blue != prev) ++changes;
      prev = blue;
    }
    return changes;
  };
  EXPECT_LE(runs(row_of(0.2)), 2);   // solid: one run
  EXPECT_GE(runs(row_of(0.6)), 20);  // dashed: many
}

}  // namespace
}  // namespace curio
