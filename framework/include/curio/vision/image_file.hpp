// SPDX-License-Identifier: MIT
// curio/vision/image_file.hpp: checks of image files before anything relies on them.
#pragma once

#include <string>

namespace curio {

/// The largest width or height curio reads (CLEVR renders are 480 x 320); a header that
/// claims more is refused before any pixel buffer is allocated.
inline constexpr int kMaxImageSide = 16384;
/// The most pixels an image may have (8192 x 8192): a few-kilobyte PNG can claim 16384 x
/// 16384, whose decoding would ask for a gigabyte.
inline constexpr long long kMaxImagePixels = 1LL << 26;

struct ImageFileSize {
  int width = 0;
  int height = 0;
};

/// Reads only the header of a PNG or JPEG file and returns its pixel size. Throws
/// curio::Error naming the path for a missing, empty or unreadable file, one that is not a
/// regular file (a directory, or a named pipe, which is never waited on), a file that is
/// neither PNG nor JPEG, a malformed header, a side outside 1..kMaxImageSide or more than
/// kMaxImagePixels pixels.
ImageFileSize probe_image_file(const std::string& path);

/// probe_image_file(), then a complete decode: a truncated or corrupt file, or pixels whose
/// size differs from the header's, is an error. Returns the size.
ImageFileSize verify_image_file(const std::string& path);

}  // namespace curio
