// SPDX-License-Identifier: MIT
// vision/cnn_extractor.cpp: a learned extractor, an ONNX network run by OpenCV's dnn module.
#include <curio/vision/cnn_extractor.hpp>

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <mutex>
#include <unordered_map>

#include <opencv2/dnn.hpp>

#include <curio/errors.hpp>
#include <curio/vision/box_crops.hpp>

namespace curio::vision {
namespace {

constexpr long long kMaxModelBytes = 64LL << 20;

/// FNV-1a 64 of the network's bytes, as 16 hex digits: the cache's name for the network.
std::string fingerprint(const std::string& bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string read_model(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ConfigError(path + ": no such file (the CNN's ONNX model)");
  if (!S_ISREG(st.st_mode)) throw ConfigError(path + ": not a regular file (the CNN's ONNX model)");
  if (st.st_size > kMaxModelBytes)
    throw ConfigError(path + ": larger than 64 MiB; not a curio feature network");
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw ConfigError(path + ": cannot read");
  return bytes;
}

cv::dnn::Net load_net(const std::string& bytes, const std::string& path) {
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    throw ConfigError(path + ": not an ONNX network OpenCV can run (" + e.msg + ")");
  }
}

class CnnExtractor final : public FeatureExtractor {
 public:
  CnnExtractor(std::string path, std::string bytes, int input_size)
      : path_(std::move(path)),
        bytes_(std::move(bytes)),
        size_(input_size),
        sha_(fingerprint(bytes_)) {
    // One forward pass of a grey crop fixes the feature width and proves the file runs.
    const std::vector<uint8_t> grey(static_cast<size_t>(size_) * size_ * 3, 128);
    const cv::Mat out = forward({grey});
    if (out.dims != 2 || out.rows != 1 || out.cols < 1)
      throw ConfigError(path_ + ": the network must map 1 x 3 x " + std::to_string(size_) + " x " +
                        std::to_string(size_) + " to one row of features");
    dim_ = out.cols;
  }

  std::string name() const override { return "cnn"; }
  std::string version() const override { return "1-" + std::to_string(size_) + "-" + sha_; }
  int dimension() const override { return dim_; }
  std::vector<std::string> feature_names() const override {
    std::vector<std::string> names;
    for (int i = 0; i < dim_; ++i) names.push_back("cnn." + std::to_string(i));
    return names;
  }

  FeatureMatrix extract(const PixelImage& image, const std::vector<Box>& boxes) const override {
    FeatureMatrix rows(static_cast<Eigen::Index>(boxes.size()), dim_);
    if (boxes.empty()) return rows;
    std::vector<std::vector<uint8_t>> crops;
    crops.reserve(boxes.size());
    for (const Box& b : boxes) crops.push_back(square_box_crop(image, b, size_));
    const cv::Mat out = forward(crops);
    for (int r = 0; r < out.rows; ++r)
      for (int c = 0; c < dim_; ++c) rows(r, c) = out.at<float>(r, c);
    return rows;
  }

 private:
  /// N crops (RGB bytes) as an N x 3 x S x S blob of values in [0, 1], through the network.
  cv::Mat forward(const std::vector<std::vector<uint8_t>>& crops) const {
    const int n = static_cast<int>(crops.size());
    const int dims[] = {n, 3, size_, size_};
    cv::Mat blob(4, dims, CV_32F);
    float* p = blob.ptr<float>();
    const size_t plane = static_cast<size_t>(size_) * size_;
    for (int i = 0; i < n; ++i)
      for (int ch = 0; ch < 3; ++ch)
        for (size_t k = 0; k < plane; ++k)
          p[(static_cast<size_t>(i) * 3 + ch) * plane + k] = crops[i][3 * k + ch] / 255.0f;
    // A cv::dnn::Net is not safe to share between threads: one per thread and network.
    thread_local std::unordered_map<std::string, cv::dnn::Net> nets;
    auto it = nets.find(sha_);
    if (it == nets.end()) it = nets.emplace(sha_, load_net(bytes_, path_)).first;
    try {
      it->second.setInput(blob);
      cv::Mat out = it->second.forward().clone();
      return out.reshape(1, n);
    } catch (const cv::Exception& e) {
      throw Error(path_ + ": the network failed on a batch of " + std::to_string(n) + " crops (" +
                  e.msg + ")");
    }
  }

  std::string path_, bytes_;
  int size_ = 0;
  std::string sha_;
  int dim_ = 0;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_cnn_extractor(const std::string& onnx_path, int input_size) {
  if (input_size < 8 || input_size > 256)
    throw ConfigError("cnn: input size must be in 8..256, got " + std::to_string(input_size));
  std::string bytes = read_model(onnx_path);
  return std::make_unique<CnnExtractor>(onnx_path, std::move(bytes), input_size);
}

}  // namespace curio::vision
