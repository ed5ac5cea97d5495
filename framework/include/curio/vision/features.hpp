// SPDX-License-Identifier: MIT
// curio/vision/features.hpp: frozen per-box feature extractors (pixels inside object boxes
// to fixed-length vectors) and their per-dataset on-disk cache (docs/vision.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <curio/eigen.hpp>

#include <curio/box.hpp>
#include <curio/image.hpp>

namespace curio::vision {

/// An 8-bit, 3-channel image in blue, green, red byte order (OpenCV's), rows packed.
struct PixelImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> bgr;  ///< height x width x 3 bytes

  uint8_t* pixel(int x, int y) { return bgr.data() + 3 * (static_cast<size_t>(y) * width + x); }
  const uint8_t* pixel(int x, int y) const {
    return bgr.data() + 3 * (static_cast<size_t>(y) * width + x);
  }
  /// A width x height image of one colour (given as red, green, blue: tests paint with it).
  static PixelImage filled(int width, int height, uint8_t red, uint8_t green, uint8_t blue);
};

/// Decodes an image file (PNG, JPEG, ...) into BGR bytes; grey and alpha images are
/// converted. Throws curio::Error naming the path when it cannot be read.
PixelImage read_image(const std::string& path);

/// Rows of features, one per box, as single-precision numbers (the cache's precision, so
/// values computed now and values reloaded later are bit-identical).
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A frozen descriptor of the pixels in object boxes. A pure function of the image's pixels
/// and the boxes: nothing else of a scene reaches it. Implementations are stateless, so one
/// instance may serve many threads.
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  /// Registry name, e.g. "clevr"; part of the cache key.
  virtual std::string name() const = 0;
  /// Bumped whenever any feature changes value; part of the cache key.
  virtual std::string version() const = 0;
  /// Length of one box's feature vector.
  virtual int dimension() const = 0;
  /// One name per dimension ("color.dominant_L", "hog.17", ...), for docs and debugging.
  virtual std::vector<std::string> feature_names() const = 0;
  /// Features of every box of one image (rows in box order). All boxes are passed at once
  /// because an object's visible pixels depend on the boxes in front of it.
  virtual FeatureMatrix extract(const PixelImage& image, const std::vector<Box>& boxes) const = 0;
};

/// CLEVR-style renders: colour, material, shape and perspective-normalised size cues.
std::unique_ptr<FeatureExtractor> make_clevr_extractor();
/// Real photographs (ARID): colour histograms, texture (LBP, gradients) and shape.
std::unique_ptr<FeatureExtractor> make_arid_extractor();
/// "clevr" or "arid"; throws curio::ConfigError listing the names otherwise.
std::unique_ptr<FeatureExtractor> make_extractor(const std::string& name);

/// The features of every box of one dataset: rows image by image, boxes in order.
struct DatasetFeatures {
  std::string dataset_id;
  std::string extractor;        ///< name() of the extractor
  std::string version;          ///< version() of the extractor
  std::vector<int> row_offset;  ///< image i owns rows [row_offset[i], row_offset[i + 1])
  FeatureMatrix rows;

  int num_images() const { return static_cast<int>(row_offset.size()) - 1; }
  int num_boxes(int image) const { return row_offset[image + 1] - row_offset[image]; }
  /// Feature row of box `box` of image `image`.
  auto row(int image, int box) const { return rows.row(row_offset[image] + box); }
};

/// How dataset features are obtained.
struct FeatureOptions {
  std::string cache_dir;  ///< root of the on-disk cache; empty: no disk cache
  bool use_cache = true;  ///< read and write the disk cache
  int threads = 0;        ///< extraction threads; 0: all cores
  /// Progress and cache messages (level as in curio::Logger, message); may be empty.
  std::function<void(int, const std::string&)> log;
};

/// Extracts the features of every box of every image of `dataset` (no cache involved).
/// `log`, when given, hears a progress line (level info) at most every 10 seconds.
DatasetFeatures compute_dataset_features(
    const FeatureExtractor& extractor, const DatasetRef& dataset, int threads = 0,
    const std::function<void(int, const std::string&)>& log = {});

/// The cache file of (dataset, extractor): <cache_dir>/<extractor>-<version>/<id>-<key>.feat,
/// where <key> hashes the dataset id, image paths and boxes.
std::string feature_cache_path(const std::string& cache_dir, const FeatureExtractor& extractor,
                               const DatasetRef& dataset);

/// The features of `dataset`: from this process's memory when another caller already has
/// them, else from the disk cache when it holds a matching file, else computed and written
/// to the cache (temporary file, then rename). Concurrent callers for the same dataset wait
/// for one computation.
std::shared_ptr<const DatasetFeatures> dataset_features(const FeatureExtractor& extractor,
                                                        const DatasetRef& dataset,
                                                        const FeatureOptions& options);

/// Drops this process's in-memory copies (they are kept for the life of the process
/// otherwise), so that the next dataset_features() call goes to the disk cache again.
void forget_memoized_features();

/// Serialises features (the cache file format, docs/vision.md) and reads them back; the
/// reader throws curio::Error on a malformed or truncated file.
std::string serialize_features(const DatasetFeatures& features, const std::string& key);
DatasetFeatures deserialize_features(const std::string& bytes, const std::string& expected_key);

}  // namespace curio::vision
