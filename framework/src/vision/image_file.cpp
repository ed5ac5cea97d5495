// SPDX-License-Identifier: MIT
// Image file checks (curio/vision/image_file.hpp).
#include <curio/io/bounded_read.hpp>
#include <curio/vision/image_file.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include <curio/errors.hpp>

namespace curio {
namespace {

/// The file's first `limit` bytes (all of them when 0), read without blocking: a named
/// pipe would wait for a writer for ever, and a directory reads as nothing.
std::vector<unsigned char> read_bytes(const std::string& path, size_t limit = 0) {
  if (::access(path.c_str(), R_OK) != 0)
    throw Error("image '" + path + "' does not exist or cannot be read");
  const std::string bytes =
      read_regular_file(path, kMaxImageBytes, "image", "an image file", limit);
  return std::vector<unsigned char>(bytes.begin(), bytes.end());
}

uint32_t be32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
}

bool is_png(const std::vector<unsigned char>& b) {
  static const unsigned char magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::equal(magic, magic + 8, b.begin());
}
bool is_jpeg(const std::vector<unsigned char>& b) {
  return b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff;
}

ImageFileSize png_size(const std::vector<unsigned char>& b, const std::string& path) {
  // The first chunk is IHDR: length 13, then width and height as big-endian integers.
  if (b.size() < 33 || be32(&b[8]) != 13 || std::string(b.begin() + 12, b.begin() + 16) != "IHDR")
    throw Error("image '" + path + "': truncated or malformed PNG header");
  const uint32_t w = be32(&b[16]), h = be32(&b[20]);
  if (w > static_cast<uint32_t>(kMaxImageSide) || h > static_cast<uint32_t>(kMaxImageSide))
    throw Error("image '" + path + "': header claims " + std::to_string(w) + " x " +
                std::to_string(h) + " pixels, more than curio reads (" +
                std::to_string(kMaxImageSide) + " per side)");
  return {static_cast<int>(w), static_cast<int>(h)};
}

// Walks the chunk list to IEND: a cut file is caught here, before libpng (which would
// print its own complaint to stderr) ever sees it.
void check_png_chunks(const std::vector<unsigned char>& b, const std::string& path) {
  size_t at = 8;
  while (at + 12 <= b.size()) {
    const uint64_t len = be32(&b[at]);
    const std::string type(b.begin() + static_cast<long>(at) + 4,
                           b.begin() + static_cast<long>(at) + 8);
    if (at + 12 + len > b.size()) break;
    if (type == "IEND") return;
    at += 12 + len;
  }
  throw Error("image '" + path + "' is truncated or corrupt (its PNG chunks end before IEND)");
}

ImageFileSize jpeg_size(const std::vector<unsigned char>& b, const std::string& path) {
  // Walk the marker segments to the first start-of-frame (SOF0..SOF15 but DHT/JPG/DAC).
  size_t at = 2;
  while (at + 4 <= b.size()) {
    if (b[at] != 0xff) break;
    const unsigned char marker = b[at + 1];
    if (marker == 0xff) {  // fill byte
      ++at;
      continue;
    }
    const size_t len = (size_t(b[at + 2]) << 8) | b[at + 3];
    if (len < 2) break;
    const bool sof =
        marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      if (at + 9 > b.size()) break;
      const int h = (b[at + 5] << 8) | b[at + 6];
      const int w = (b[at + 7] << 8) | b[at + 8];
      if (w > kMaxImageSide || h > kMaxImageSide)
        throw Error("image '" + path + "': header claims " + std::to_string(w) + " x " +
                    std::to_string(h) + " pixels, more than curio reads (" +
                    std::to_string(kMaxImageSide) + " per side)");
      return {w, h};
    }
    at += 2 + len;
  }
  throw Error("image '" + path + "': truncated or malformed JPEG header");
}

ImageFileSize size_of(const std::vector<unsigned char>& b, const std::string& path) {
  if (b.empty()) throw Error("image '" + path + "' is empty (0 bytes)");
  ImageFileSize s;
  if (is_png(b))
    s = png_size(b, path);
  else if (is_jpeg(b))
    s = jpeg_size(b, path);
  else
    throw Error("image '" + path + "' is neither a PNG nor a JPEG file");
  if (s.width < 1 || s.height < 1)
    throw Error("image '" + path + "': header claims an empty image (" + std::to_string(s.width) +
                " x " + std::to_string(s.height) + ")");
  if (static_cast<long long>(s.width) * s.height > kMaxImagePixels)
    throw Error("image '" + path + "' is " + std::to_string(s.width) + " x " +
                std::to_string(s.height) + " pixels by its header, more than curio decodes (" +
                std::to_string(kMaxImagePixels) + " pixels, 8192 x 8192)");
  return s;
}

}  // namespace

ImageFileSize probe_image_file(const std::string& path) {
  // A PNG header fits in 33 bytes; a JPEG's frame header may follow large EXIF segments.
  std::vector<unsigned char> head = read_bytes(path, 1 << 16);
  if (is_jpeg(head) && head.size() == (1u << 16)) head = read_bytes(path);
  return size_of(head, path);
}

ImageFileSize verify_image_file(const std::string& path) {
  const std::vector<unsigned char> bytes = read_bytes(path);
  const ImageFileSize s = size_of(bytes, path);
  if (is_png(bytes)) check_png_chunks(bytes, path);
  // libjpeg decodes a truncated stream into a grey-padded image with only a warning: a
  // complete JPEG ends with the end-of-image marker.
  if (is_jpeg(bytes) &&
      (bytes.size() < 4 || bytes[bytes.size() - 2] != 0xff || bytes[bytes.size() - 1] != 0xd9))
    throw Error("image '" + path + "' is a truncated JPEG (no end-of-image marker)");
  const auto level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::Mat m;
  try {
    m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    m.release();
  }
  cv::utils::logging::setLogLevel(level);
  if (m.empty()) throw Error("image '" + path + "' is truncated or corrupt (cannot be decoded)");
  if (m.cols != s.width || m.rows != s.height)
    throw Error("image '" + path + "' decodes to " + std::to_string(m.cols) + " x " +
                std::to_string(m.rows) + " pixels, but its header says " + std::to_string(s.width) +
                " x " + std::to_string(s.height));
  return s;
}

}  // namespace curio
