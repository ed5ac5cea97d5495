// SPDX-License-Identifier: MIT
// curio/box.hpp: axis-aligned object boxes in image pixels.
#pragma once

namespace curio {

/// A box in pixel-edge coordinates: (0,0) is the image's top-left corner, x grows to the
/// right and y downwards; x1 <= x2 and y1 <= y2.
struct Box {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;

  double width() const { return x2 - x1; }
  double height() const { return y2 - y1; }
  double area() const { return width() * height(); }
  double center_x() const { return 0.5 * (x1 + x2); }
  double center_y() const { return 0.5 * (y1 + y2); }
  /// The box's bottom edge; a larger bottom y means nearer the camera on a ground plane.
  double bottom() const { return y2; }
};

/// Intersection over union of two boxes (0 when either is empty).
inline double iou(const Box& a, const Box& b) {
  const double ix = (a.x2 < b.x2 ? a.x2 : b.x2) - (a.x1 > b.x1 ? a.x1 : b.x1);
  const double iy = (a.y2 < b.y2 ? a.y2 : b.y2) - (a.y1 > b.y1 ? a.y1 : b.y1);
  if (ix <= 0 || iy <= 0) return 0.0;
  const double inter = ix * iy;
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace curio
