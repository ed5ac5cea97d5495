// SPDX-License-Identifier: MIT
// curio/vision/cnn_extractor.hpp: features from a small convolutional network trained
// offline (scripts/vision/train_generic_cnn.py) and run from its ONNX file through
// OpenCV's dnn module: each box's square crop (curio/vision/box_crops.hpp) in, one vector out.
#pragma once

#include <memory>
#include <string>

#include <curio/vision/features.hpp>

namespace curio::vision {

/// Loads `onnx_path` (a regular file, at most 64 MiB) and checks it maps a
/// 1 x 3 x input_size x input_size batch of RGB values in [0, 1] to one row of features.
/// name() is "cnn"; version() holds the input size and an FNV-1a 64 hash of the file, so
/// features of another network never share a cache entry. Throws curio::ConfigError.
std::unique_ptr<FeatureExtractor> make_cnn_extractor(const std::string& onnx_path, int input_size);

}  // namespace curio::vision
