// SPDX-License-Identifier: MIT
#include <curio/vision/box_crops.hpp>

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/errors.hpp>

namespace curio::vision {

std::vector<uint8_t> square_box_crop(const PixelImage& image, const Box& box, int size) {
  if (size < 1) throw Error("square_box_crop: size must be positive");
  if (image.width < 1 || image.height < 1) throw Error("square_box_crop: empty image");
  const double side = std::max({box.width(), box.height(), 1.0});
  // Whole pixels of the square, in image coordinates (may reach outside the image).
  const int x0 = static_cast<int>(std::floor(box.center_x() - side / 2));
  const int y0 = static_cast<int>(std::floor(box.center_y() - side / 2));
  const int n = std::max(1, static_cast<int>(std::lround(side)));
  const cv::Mat whole(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.bgr.data()));
  // The part inside the image, then the border repeated to fill the square.
  const int ix0 = std::clamp(x0, 0, image.width - 1), iy0 = std::clamp(y0, 0, image.height - 1);
  const int ix1 = std::clamp(x0 + n, ix0 + 1, image.width);
  const int iy1 = std::clamp(y0 + n, iy0 + 1, image.height);
  cv::Mat square;
  cv::copyMakeBorder(whole(cv::Rect(ix0, iy0, ix1 - ix0, iy1 - iy0)), square, std::max(0, iy0 - y0),
                     std::max(0, y0 + n - iy1), std::max(0, ix0 - x0), std::max(0, x0 + n - ix1),
                     cv::BORDER_REPLICATE);
  cv::Mat small;
  cv::resize(square, small, cv::Size(size, size), 0, 0,
             square.cols >= size ? cv::INTER_AREA : cv::INTER_LINEAR);
  std::vector<uint8_t> out(static_cast<size_t>(size) * size * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const cv::Vec3b& p = small.at<cv::Vec3b>(y, x);
      uint8_t* o = out.data() + 3 * (static_cast<size_t>(y) * size + x);
      o[0] = p[2];
      o[1] = p[1];
      o[2] = p[0];
    }
  return out;
}

}  // namespace curio::vision
