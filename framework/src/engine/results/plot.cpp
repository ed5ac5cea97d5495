// SPDX-License-Identifier: MIT
// Line charts as SVG and PNG (curio/engine/results/plot.hpp). Both outputs share one layout so
// that the PNG is a faithful raster of the SVG.
#include <curio/engine/results/plot.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/io/number_text.hpp>

namespace curio {
namespace {

// Colour-blind-safe palette (Okabe-Ito), as RGB.
const int kColors[][3] = {{0, 114, 178}, {213, 94, 0},   {0, 158, 115},  {204, 121, 167},
                          {230, 159, 0}, {86, 180, 233}, {240, 228, 66}, {0, 0, 0}};
constexpr size_t kNumColors = sizeof kColors / sizeof kColors[0];

// Line styles, in SVG units (dash, gap, ...). Series 0-7 are solid in the eight colours;
// 8-15 take the colours again dashed, 16-23 dotted: Table 1's nine policies and more stay
// apart even in grey print, and a chart of at most eight series is drawn as before.
struct Dash {
  const char* svg;              // stroke-dasharray; empty: solid
  std::vector<double> pattern;  // the same for the PNG
};
const Dash& dash_of(size_t i) {
  static const Dash kDashes[] = {{"", {}}, {"7,4", {7, 4}}, {"1.5,3", {1.5, 3}}};
  return kDashes[(i / kNumColors) % 3];
}

// ` stroke-dasharray="..."` for series i, nothing when it is solid.
std::string svg_dash(size_t i) {
  const Dash& d = dash_of(i);
  return d.svg[0] ? std::string(" stroke-dasharray=\"") + d.svg + "\"" : std::string();
}

struct Layout {
  double width = 640, height = 420;
  double left = 64, right = 170, top = 40, bottom = 56;
  double x0, x1;  // data range
  double y0, y1;
  bool integral_x = true;  // every x is a whole number (rounds, images): whole ticks only
  double px(double x) const {
    return left + (x - x0) / (x1 - x0 > 0 ? x1 - x0 : 1) * (width - left - right);
  }
  double py(double y) const {
    y = std::clamp(y, y0, y1);  // bands may reach past the axis range
    return height - bottom - (y - y0) / (y1 - y0 > 0 ? y1 - y0 : 1) * (height - top - bottom);
  }
};

Layout layout_of(const Chart& c) {
  Layout l;
  l.x0 = 1e300, l.x1 = -1e300;
  for (const auto& s : c.series)
    for (double x : s.x) {
      l.x0 = std::min(l.x0, x), l.x1 = std::max(l.x1, x);
      l.integral_x = l.integral_x && std::fabs(x - std::round(x)) < 1e-9;
    }
  if (l.x0 > l.x1) l.x0 = 0, l.x1 = 1;
  l.y0 = c.y_min;
  l.y1 = c.y_max;
  // The legend column is as wide as its longest label (11 px text: about 6.4 px a
  // character), so that no label is clipped at the right edge.
  size_t longest = 0;
  for (const auto& s : c.series) longest = std::max(longest, s.label.size());
  // The canvas grows with it: the plot area keeps its 456 px whatever the labels.
  l.right = std::clamp(46.0 + 6.4 * static_cast<double>(longest), 120.0, 400.0);
  l.width = 640 - 120 + l.right;
  return l;
}

std::string tick_label(double v) {
  return format_fixed(v, std::fabs(v - std::round(v)) < 1e-9 ? 0 : 1);
}

std::vector<double> ticks(double lo, double hi, int target, bool integral = false) {
  const double span = hi - lo > 0 ? hi - lo : 1;
  const double raw = integral ? std::max(1.0, span / target) : span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  // 2.5 would put ticks between whole rounds (2.5, 7.5) on an axis of whole numbers.
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (integral && m == 2.5 && mag < 10) continue;
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9; v += step) t.push_back(v);
  return t;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '&')
      o += "&amp;";
    else if (ch == '<')
      o += "&lt;";
    else if (ch == '>')
      o += "&gt;";
    else
      o += ch;
  }
  return o;
}

std::string rgb(int i) {
  const int* c = kColors[static_cast<size_t>(i) % kNumColors];
  char b[32];
  std::snprintf(b, sizeof b, "rgb(%d,%d,%d)", c[0], c[1], c[2]);
  return b;
}

}  // namespace

std::string chart_svg(const Chart& c) {
  const Layout l = layout_of(c);
  const std::string w = format_fixed(l.width, 2);
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w +
                  "\" height=\"420\" "
                  "viewBox=\"0 0 " +
                  w +
                  " 420\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
                  "<rect width=\"" +
                  w + "\" height=\"420\" fill=\"white\"/>\n";
  s += "<text x=\"" + format_fixed(l.left, 2) +
       "\" y=\"24\" font-size=\"15\" font-weight=\"bold\">" + escape(c.title) + "</text>\n";
  for (double t : ticks(l.y0, l.y1, 5)) {
    s += "<line x1=\"" + format_fixed(l.left, 2) + "\" x2=\"" + format_fixed(l.width - l.right, 2) +
         "\" y1=\"" + format_fixed(l.py(t), 2) + "\" y2=\"" + format_fixed(l.py(t), 2) +
         "\" stroke=\"#ddd\"/>\n";
    s += "<text x=\"" + format_fixed(l.left - 6, 2) + "\" y=\"" + format_fixed(l.py(t) + 4, 2) +
         "\" font-size=\"11\" text-anchor=\"end\">" + tick_label(t) + "</text>\n";
  }
  for (double t : ticks(l.x0, l.x1, 8, l.integral_x))
    s += "<text x=\"" + format_fixed(l.px(t), 2) + "\" y=\"" +
         format_fixed(l.height - l.bottom + 16, 2) + "\" font-size=\"11\" text-anchor=\"middle\">" +
         tick_label(t) + "</text>\n";
  s += "<rect x=\"" + format_fixed(l.left, 2) + "\" y=\"" + format_fixed(l.top, 2) + "\" width=\"" +
       format_fixed(l.width - l.left - l.right, 2) + "\" height=\"" +
       format_fixed(l.height - l.top - l.bottom, 2) + "\" fill=\"none\" stroke=\"#333\"/>\n";
  s += "<text x=\"" + format_fixed((l.left + l.width - l.right) / 2, 2) + "\" y=\"" +
       format_fixed(l.height - 20, 2) + "\" font-size=\"12\" text-anchor=\"middle\">" +
       escape(c.x_label) + "</text>\n";
  s += "<text transform=\"translate(16," + format_fixed((l.top + l.height - l.bottom) / 2, 2) +
       ") rotate(-90)\" font-size=\"12\" text-anchor=\"middle\">" + escape(c.y_label) + "</text>\n";
  for (size_t i = 0; i < c.series.size(); ++i) {
    const Series& se = c.series[i];
    if (!se.lo.empty() && se.lo.size() == se.x.size() && se.hi.size() == se.x.size()) {
      std::string pts;
      for (size_t j = 0; j < se.x.size(); ++j)
        pts += format_fixed(l.px(se.x[j]), 2) + "," + format_fixed(l.py(se.hi[j]), 2) + " ";
      for (size_t j = se.x.size(); j-- > 0;)
        pts += format_fixed(l.px(se.x[j]), 2) + "," + format_fixed(l.py(se.lo[j]), 2) + " ";
      s += "<polygon points=\"" + pts + "\" fill=\"" + rgb(static_cast<int>(i)) +
           "\" fill-opacity=\"0.18\" stroke=\"none\"/>\n";
    }
    std::string pts;
    for (size_t j = 0; j < se.x.size(); ++j)
      pts += format_fixed(l.px(se.x[j]), 2) + "," + format_fixed(l.py(se.y[j]), 2) + " ";
    s += "<polyline points=\"" + pts + "\" fill=\"none\" stroke=\"" + rgb(static_cast<int>(i)) +
         "\" stroke-width=\"2\"" + svg_dash(i) + "/>\n";
    const double ly = l.top + 14 + 20.0 * i;
    s += "<line x1=\"" + format_fixed(l.width - l.right + 12, 2) + "\" x2=\"" +
         format_fixed(l.width - l.right + 32, 2) + "\" y1=\"" + format_fixed(ly - 4, 2) +
         "\" y2=\"" + format_fixed(ly - 4, 2) + "\" stroke=\"" + rgb(static_cast<int>(i)) +
         "\" stroke-width=\"3\"" + svg_dash(i) + "/>\n";
    s += "<text x=\"" + format_fixed(l.width - l.right + 38, 2) + "\" y=\"" + format_fixed(ly, 2) +
         "\" font-size=\"11\">" + escape(se.label) + "</text>\n";
  }
  if (!c.footnote.empty())
    s += "<text x=\"" + format_fixed(l.left, 2) + "\" y=\"" + format_fixed(l.height - 4, 2) +
         "\" font-size=\"10\" "
         "fill=\"#555\">" +
         escape(c.footnote) + "</text>\n";
  return s + "</svg>\n";
}

// OpenCV's Hershey fonts are ASCII only.
static std::string ascii(const std::string& s) {
  std::string o;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "\u00b1") == 0) {
      o += "+/-";
      ++i;
    } else if (static_cast<unsigned char>(s[i]) < 0x80) {
      o += s[i];
    }
  }
  return o;
}

namespace {

// The PNG chart's pixels and the layout it shares with the SVG, in SVG units (k pixels each).
struct PngCanvas {
  cv::Mat img;
  Layout l;
  double k = 2.0;  // PNG pixels per SVG unit
  cv::Point at(double x, double y) const {
    return cv::Point(static_cast<int>(x * k), static_cast<int>(y * k));
  }
};

constexpr int kPngFont = cv::FONT_HERSHEY_SIMPLEX;

// Series i's colour, in OpenCV's BGR order.
cv::Scalar png_color(size_t i) {
  const int* c3 = kColors[i % kNumColors];
  return cv::Scalar(c3[2], c3[1], c3[0]);
}

// The chart's texts in ASCII, which is all the Hershey fonts can draw.
Chart ascii_chart(const Chart& chart) {
  Chart c = chart;
  c.title = ascii(c.title);
  c.x_label = ascii(c.x_label);
  c.y_label = ascii(c.y_label);
  c.footnote = ascii(c.footnote);
  for (auto& se : c.series) se.label = ascii(se.label);
  return c;
}

// The grid lines of the y ticks, and the labels of both axes' ticks.
void draw_png_ticks(PngCanvas& canvas) {
  const Layout& l = canvas.l;
  const double k = canvas.k;
  for (double t : ticks(l.y0, l.y1, 5)) {
    cv::line(canvas.img, canvas.at(l.left, l.py(t)), canvas.at(l.width - l.right, l.py(t)),
             cv::Scalar(221, 221, 221), 1);
    const std::string s = tick_label(t);
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, kPngFont, 0.6, 1, &base);
    cv::putText(canvas.img, s,
                cv::Point(static_cast<int>((l.left - 6) * k) - sz.width,
                          static_cast<int>((l.py(t) + 4) * k)),
                kPngFont, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (double t : ticks(l.x0, l.x1, 8, l.integral_x)) {
    const std::string s = tick_label(t);
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, kPngFont, 0.6, 1, &base);
    cv::putText(canvas.img, s,
                cv::Point(static_cast<int>(l.px(t) * k) - sz.width / 2,
                          static_cast<int>((l.height - l.bottom + 18) * k)),
                kPngFont, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
}

// Each series' confidence band, blended in lightly so that overlapping bands stay readable.
void draw_png_bands(PngCanvas& canvas, const Chart& c) {
  const Layout& l = canvas.l;
  for (size_t i = 0; i < c.series.size(); ++i) {
    const Series& se = c.series[i];
    if (!se.lo.empty() && se.lo.size() == se.x.size() && se.hi.size() == se.x.size()) {
      std::vector<cv::Point> poly;
      for (size_t j = 0; j < se.x.size(); ++j)
        poly.push_back(canvas.at(l.px(se.x[j]), l.py(se.hi[j])));
      for (size_t j = se.x.size(); j-- > 0;)
        poly.push_back(canvas.at(l.px(se.x[j]), l.py(se.lo[j])));
      cv::Mat overlay = canvas.img.clone();
      cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{poly}, png_color(i), cv::LINE_AA);
      cv::addWeighted(overlay, 0.18, canvas.img, 0.82, 0, canvas.img);
    }
  }
}

// A polyline through `points` (SVG units) in series i's colour and dash, `thickness` PNG
// pixels wide. OpenCV draws no dashes: the pattern is walked along the whole line, so it
// runs on across the corners as the SVG's does.
void draw_png_polyline(PngCanvas& canvas, const std::vector<cv::Point2d>& points, size_t i,
                       int thickness, int line_type) {
  const cv::Scalar color = png_color(i);
  const std::vector<double>& pattern = dash_of(i).pattern;
  auto px = [&](const cv::Point2d& p) { return canvas.at(p.x, p.y); };
  if (pattern.empty()) {
    for (size_t j = 1; j < points.size(); ++j)
      cv::line(canvas.img, px(points[j - 1]), px(points[j]), color, thickness, line_type);
    return;
  }
  size_t part = 0;           // index into the pattern; even: dash, odd: gap
  double left = pattern[0];  // SVG units left of the current part
  for (size_t j = 1; j < points.size(); ++j) {
    cv::Point2d a = points[j - 1];
    const cv::Point2d b = points[j];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    while (len > 1e-9) {
      const double step = std::min(left, len);
      const cv::Point2d e = a + (b - a) * (step / len);
      if (part % 2 == 0) cv::line(canvas.img, px(a), px(e), color, thickness, line_type);
      a = e, len -= step, left -= step;
      if (left <= 1e-9) part = (part + 1) % pattern.size(), left = pattern[part];
    }
  }
}

// Each series' mean line over the bands, and its legend entry right of the plot.
void draw_png_lines(PngCanvas& canvas, const Chart& c) {
  const Layout& l = canvas.l;
  for (size_t i = 0; i < c.series.size(); ++i) {
    const Series& se = c.series[i];
    std::vector<cv::Point2d> line;
    for (size_t j = 0; j < se.x.size(); ++j) line.emplace_back(l.px(se.x[j]), l.py(se.y[j]));
    draw_png_polyline(canvas, line, i, 3, cv::LINE_AA);
    const double ly = l.top + 14 + 20.0 * i;
    draw_png_polyline(canvas, {{l.width - l.right + 12, ly - 4}, {l.width - l.right + 32, ly - 4}},
                      i, 5, cv::LINE_8);
    cv::putText(canvas.img, se.label, canvas.at(l.width - l.right + 38, ly), kPngFont, 0.55,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
}

// The axis labels (the y label drawn horizontally and rotated into place) and the footnote.
void draw_png_labels(PngCanvas& canvas, const Chart& c) {
  const Layout& l = canvas.l;
  const double k = canvas.k;
  int base = 0;
  const cv::Size xs = cv::getTextSize(c.x_label, kPngFont, 0.65, 1, &base);
  cv::putText(canvas.img, c.x_label,
              cv::Point(static_cast<int>((l.left + l.width - l.right) / 2 * k) - xs.width / 2,
                        static_cast<int>((l.height - 22) * k)),
              kPngFont, 0.65, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const cv::Size ys = cv::getTextSize(c.y_label, kPngFont, 0.65, 1, &base);
  cv::Mat label(ys.height + base + 4, ys.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(label, c.y_label, cv::Point(2, ys.height + 1), kPngFont, 0.65, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int cy = static_cast<int>((l.top + l.height - l.bottom) / 2 * k) - rotated.rows / 2;
  if (cy >= 0 && cy + rotated.rows <= canvas.img.rows && rotated.cols + 8 < canvas.img.cols)
    rotated.copyTo(canvas.img(cv::Rect(8, cy, rotated.cols, rotated.rows)));
  if (!c.footnote.empty())
    cv::putText(canvas.img, c.footnote, canvas.at(l.left, l.height - 5), kPngFont, 0.5,
                cv::Scalar(85, 85, 85), 1, cv::LINE_AA);
}

}  // namespace

std::string chart_png(const Chart& chart) {
  const Chart c = ascii_chart(chart);
  PngCanvas canvas;
  canvas.l = layout_of(c);
  const Layout& l = canvas.l;
  canvas.img = cv::Mat(static_cast<int>(l.height * canvas.k), static_cast<int>(l.width * canvas.k),
                       CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(canvas.img, c.title, canvas.at(l.left, 26), kPngFont, 0.9, cv::Scalar(0, 0, 0), 2,
              cv::LINE_AA);
  draw_png_ticks(canvas);
  draw_png_bands(canvas, c);
  draw_png_lines(canvas, c);
  cv::rectangle(canvas.img, canvas.at(l.left, l.top),
                canvas.at(l.width - l.right, l.height - l.bottom), cv::Scalar(51, 51, 51), 1);
  draw_png_labels(canvas, c);
  std::vector<unsigned char> buf;
  cv::imencode(".png", canvas.img, buf, {cv::IMWRITE_PNG_COMPRESSION, 6});
  return std::string(buf.begin(), buf.end());
}

}  // namespace curio
