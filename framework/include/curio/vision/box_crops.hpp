// SPDX-License-Identifier: MIT
// curio/vision/box_crops.hpp: one box of an image as a small square picture, the input of a
// learned feature extractor. The same function cuts the crops a network is trained on
// (curio-vision crops) and the crops it sees in curio, so training and use agree exactly.
#pragma once

#include <cstdint>
#include <vector>

#include <curio/box.hpp>
#include <curio/vision/features.hpp>

namespace curio::vision {

/// The box's enclosing square (side = the box's longer side, centred on the box, so an
/// object keeps its proportions), with the image's border pixels repeated where the square
/// leaves the image, resampled to size x size by area averaging. Returns size * size * 3
/// bytes, rows top to bottom, each pixel red, green, blue.
std::vector<uint8_t> square_box_crop(const PixelImage& image, const Box& box, int size);

}  // namespace curio::vision
