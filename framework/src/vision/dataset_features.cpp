// SPDX-License-Identifier: MIT
// vision/dataset_features.cpp: image decoding, features of whole datasets on a thread pool,
// and their cache (in this process's memory and on disk, docs/vision.md "Caching").
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>
#include <curio/util/parallel.hpp>
#include <curio/vision/features.hpp>
#include <curio/vision/image_file.hpp>

namespace curio::vision {
namespace fs = std::filesystem;

PixelImage PixelImage::filled(int width, int height, uint8_t red, uint8_t green, uint8_t blue) {
  PixelImage im;
  im.width = width;
  im.height = height;
  im.bgr.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < im.bgr.size(); i += 3) {
    im.bgr[i] = blue;
    im.bgr[i + 1] = green;
    im.bgr[i + 2] = red;
  }
  return im;
}

PixelImage read_image(const std::string& path) {
  if (!fs::exists(path)) throw Error("image '" + path + "' does not exist");
  // The header first: a file that claims too many pixels is refused before any is decoded.
  probe_image_file(path);
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) {
    if (!fs::exists(path)) throw Error("image '" + path + "' does not exist");
    throw Error("cannot decode image '" + path + "'");
  }
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U) throw Error("image '" + path + "': unsupported pixel depth");
  if (m.channels() == 1)
    cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4)
    cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  else if (m.channels() != 3)
    throw Error("image '" + path + "': unsupported channel count");
  PixelImage im;
  im.width = m.cols;
  im.height = m.rows;
  im.bgr.resize(static_cast<size_t>(m.cols) * m.rows * 3);
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(im.bgr.data() + static_cast<size_t>(y) * m.cols * 3, m.ptr<uint8_t>(y),
                static_cast<size_t>(m.cols) * 3);
  return im;
}

DatasetFeatures compute_dataset_features(const FeatureExtractor& extractor,
                                         const DatasetRef& dataset, int threads,
                                         const std::function<void(int, const std::string&)>& log) {
  const int n = static_cast<int>(dataset.images.size());
  const int dim = extractor.dimension();
  std::vector<FeatureMatrix> per_image(static_cast<size_t>(n));
  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  auto progress = [&] {
    const int done = ++finished;
    if (!log) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report < std::chrono::seconds(10) || done == n) return;
    last_report = now;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "%s features: %d of %d images of '%s' (%.0f s, about %.0f s left)",
                  extractor.name().c_str(), done, n, dataset.id.c_str(), elapsed,
                  elapsed / done * (n - done));
    log(2, msg);
  };
  parallel_for(n, threads, [&](int i, int) {
    const ImageRef& ref = dataset.images[static_cast<size_t>(i)];
    try {
      const PixelImage image = read_image(ref.image_path);
      per_image[static_cast<size_t>(i)] = extractor.extract(image, ref.boxes);
      // An extractor (a plug-in's, an ONNX network) that gives NaN would spread it
      // through every head that trains on the row.
      if (!per_image[static_cast<size_t>(i)].allFinite())
        throw Error(extractor.name() + " gave a feature that is not finite (NaN or infinite)");
      progress();
    } catch (const std::exception& e) {
      throw Error("dataset '" + dataset.id + "' image " + std::to_string(i) + ": " + e.what());
    }
  });

  DatasetFeatures f;
  f.dataset_id = dataset.id;
  f.extractor = extractor.name();
  f.version = extractor.version();
  f.row_offset.assign(static_cast<size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
    f.row_offset[i + 1] = f.row_offset[i] + static_cast<int>(per_image[i].rows());
  f.rows.resize(f.row_offset[n], dim);
  for (int i = 0; i < n; ++i)
    if (per_image[i].rows() > 0)
      f.rows.middleRows(f.row_offset[i], per_image[i].rows()) = per_image[i];
  return f;
}

namespace {

constexpr char kMagic[] = "CURIOFEAT1\n";

uint64_t fnv1a(uint64_t h, const std::string& s) {
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return (h ^ 0xff) * 0x100000001b3ull;  // a separator, so ("ab","c") != ("a","bc")
}

/// Hash of everything the features depend on besides the extractor: the dataset id, each
/// image's file name and size (a re-render with other settings changes the bytes even when
/// scenes.json does not), and the boxes.
std::string dataset_key(const FeatureExtractor& extractor, const DatasetRef& dataset) {
  uint64_t h = 0xcbf29ce484222325ull;
  h = fnv1a(h, extractor.name());
  h = fnv1a(h, extractor.version());
  h = fnv1a(h, dataset.id);
  h = fnv1a(h, std::to_string(dataset.images.size()));
  char buf[160];
  for (const ImageRef& ref : dataset.images) {
    std::error_code ec;
    const auto size = fs::file_size(ref.image_path, ec);
    h = fnv1a(h, fs::path(ref.image_path).filename().string());
    h = fnv1a(h, ec ? std::string("?") : std::to_string(size));
    for (const Box& b : ref.boxes) {
      h = fnv1a(h, format_fixed(b.x1, 4) + "," + format_fixed(b.y1, 4) + "," +
                       format_fixed(b.x2, 4) + "," + format_fixed(b.y2, 4));
    }
  }
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string sanitized(const std::string& s) {
  std::string out;
  for (char c : s)
    out +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_') ? c : '_';
  if (out.size() > 80) out.resize(80);
  return out;
}

/// Writes via a temporary file in the same directory and a rename: concurrent writers of
/// the same entry race harmlessly (both write identical bytes) and readers never see half a
/// file.
void write_atomic(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  static std::atomic<unsigned> counter{0};
  const fs::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                            "-" + std::to_string(counter++));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error("cannot create '" + tmp.string() + "': " + std::strerror(errno));
  const bool ok =
      std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error("cannot write '" + tmp.string() + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot rename '" + tmp.string() + "' to '" + path.string() + "'");
  }
}

using Result = std::shared_ptr<const DatasetFeatures>;

// One entry per (extractor, dataset, cache) for the life of the process: the folds of an
// evaluation all prepare the same dataset, at the same time, on different threads.
std::mutex& memo_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::shared_future<Result>>& memo() {
  static std::map<std::string, std::shared_future<Result>> m;
  return m;
}

bool matches(const DatasetFeatures& f, const DatasetRef& dataset, int dim) {
  if (f.num_images() != static_cast<int>(dataset.images.size())) return false;
  if (f.rows.cols() != dim) return false;
  for (int i = 0; i < f.num_images(); ++i)
    if (f.num_boxes(i) != static_cast<int>(dataset.images[i].boxes.size())) return false;
  return true;
}

}  // namespace

std::string serialize_features(const DatasetFeatures& f, const std::string& key) {
  nlohmann::ordered_json header;
  header["extractor"] = f.extractor;
  header["version"] = f.version;
  header["dataset_id"] = f.dataset_id;
  header["key"] = key;
  header["images"] = f.num_images();
  header["rows"] = f.rows.rows();
  header["dim"] = f.rows.cols();
  std::string out = kMagic;
  out += header.dump() + "\n";
  const size_t offsets = f.row_offset.size() * sizeof(int32_t);
  const size_t values = static_cast<size_t>(f.rows.size()) * sizeof(float);
  const size_t start = out.size();
  out.resize(start + offsets + values);
  for (size_t i = 0; i < f.row_offset.size(); ++i) {
    const int32_t v = f.row_offset[i];
    std::memcpy(&out[start + i * sizeof(int32_t)], &v, sizeof v);
  }
  if (values > 0) std::memcpy(&out[start + offsets], f.rows.data(), values);
  return out;
}

DatasetFeatures deserialize_features(const std::string& bytes, const std::string& expected_key) {
  const size_t magic = sizeof(kMagic) - 1;
  if (bytes.compare(0, magic, kMagic) != 0) throw Error("not a curio feature file");
  const size_t eol = bytes.find('\n', magic);
  if (eol == std::string::npos) throw Error("feature file: truncated header");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(bytes.substr(magic, eol - magic));
  } catch (const std::exception& e) {
    throw Error(std::string("feature file: bad header: ") + e.what());
  }
  DatasetFeatures f;
  long long images = 0, rows = 0, dim = 0;
  std::string key;
  try {
    f.extractor = h.at("extractor").get<std::string>();
    f.version = h.at("version").get<std::string>();
    f.dataset_id = h.at("dataset_id").get<std::string>();
    key = h.at("key").get<std::string>();
    images = h.at("images").get<long long>();
    rows = h.at("rows").get<long long>();
    dim = h.at("dim").get<long long>();
  } catch (const std::exception& e) {
    throw Error(std::string("feature file: bad header: ") + e.what());
  }
  if (!expected_key.empty() && key != expected_key)
    throw Error("feature file: key " + key + " does not match " + expected_key);
  if (images < 0 || rows < 0 || dim <= 0 || images > (1 << 28) || rows > (1 << 28) ||
      dim > (1 << 20))
    throw Error("feature file: implausible sizes in header");
  const size_t offsets = static_cast<size_t>(images + 1) * sizeof(int32_t);
  const size_t values = static_cast<size_t>(rows) * static_cast<size_t>(dim) * sizeof(float);
  if (bytes.size() != eol + 1 + offsets + values)
    throw Error("feature file: " + std::to_string(bytes.size()) + " bytes, expected " +
                std::to_string(eol + 1 + offsets + values) + " (truncated?)");
  const char* p = bytes.data() + eol + 1;
  f.row_offset.resize(static_cast<size_t>(images) + 1);
  for (size_t i = 0; i < f.row_offset.size(); ++i) {
    int32_t v;
    std::memcpy(&v, p + i * sizeof(int32_t), sizeof v);
    f.row_offset[i] = v;
    if (v < 0 || v > rows || (i > 0 && v < f.row_offset[i - 1]))
      throw Error("feature file: row offsets are not increasing");
  }
  if (f.row_offset.front() != 0 || f.row_offset.back() != rows)
    throw Error("feature file: row offsets do not cover the rows");
  f.rows.resize(rows, dim);
  if (values > 0) std::memcpy(f.rows.data(), p + offsets, values);
  if (!f.rows.allFinite())
    throw Error("feature file: holds a feature that is not finite (NaN or infinite)");
  return f;
}

void forget_memoized_features() {
  std::lock_guard<std::mutex> lock(memo_mutex());
  memo().clear();
}

std::string feature_cache_path(const std::string& cache_dir, const FeatureExtractor& extractor,
                               const DatasetRef& dataset) {
  return (fs::path(cache_dir) / (extractor.name() + "-" + sanitized(extractor.version())) /
          (sanitized(dataset.id) + "-" + dataset_key(extractor, dataset) + ".feat"))
      .string();
}

std::shared_ptr<const DatasetFeatures> dataset_features(const FeatureExtractor& extractor,
                                                        const DatasetRef& dataset,
                                                        const FeatureOptions& options) {
  const std::string key = dataset_key(extractor, dataset);
  const std::string memo_key = extractor.name() + "/" + extractor.version() + "/" + key + "/" +
                               (options.use_cache ? options.cache_dir : std::string());
  std::promise<Result> promise;
  std::shared_future<Result> pending;
  {
    std::lock_guard<std::mutex> lock(memo_mutex());
    auto it = memo().find(memo_key);
    if (it != memo().end())
      pending = it->second;
    else
      memo().emplace(memo_key, promise.get_future().share());
  }
  // Another caller computes or has computed it; a failed computation is removed from the
  // memo, so a later call retries instead of inheriting the error.
  if (pending.valid()) return pending.get();

  auto log = [&](int level, const std::string& m) {
    if (options.log) options.log(level, m);
  };
  try {
    const int dim = extractor.dimension();
    const bool disk = options.use_cache && !options.cache_dir.empty();
    const std::string path = disk ? feature_cache_path(options.cache_dir, extractor, dataset) : "";
    Result result;
    if (disk && fs::exists(path)) {
      try {
        std::ifstream in(path, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        DatasetFeatures f = deserialize_features(bytes, key);
        if (matches(f, dataset, dim) && f.extractor == extractor.name() &&
            f.version == extractor.version()) {
          log(2, "features of '" + dataset.id + "' loaded from " + path);
          result = std::make_shared<const DatasetFeatures>(std::move(f));
        } else {
          log(3, "feature cache " + path + " does not match the dataset; recomputing");
        }
      } catch (const std::exception& e) {
        log(3, "feature cache " + path + " is unreadable (" + e.what() + "); recomputing");
      }
    }
    if (!result) {
      const auto t0 = std::chrono::steady_clock::now();
      DatasetFeatures f =
          compute_dataset_features(extractor, dataset, options.threads, options.log);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      char msg[256];
      std::snprintf(msg, sizeof msg, "%s features of %d images (%lld boxes, %d dims) in %.2f s",
                    extractor.name().c_str(), f.num_images(), static_cast<long long>(f.rows.rows()),
                    dim, s);
      log(2, msg);
      if (disk) {
        try {
          write_atomic(path, serialize_features(f, key));
          log(2, "features cached in " + path);
        } catch (const std::exception& e) {
          log(3, std::string("cannot cache features: ") + e.what());
        }
      }
      result = std::make_shared<const DatasetFeatures>(std::move(f));
    }
    promise.set_value(result);
    return result;
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(memo_mutex());
      memo().erase(memo_key);
    }
    promise.set_exception(std::current_exception());
    throw;
  }
}

}  // namespace curio::vision
