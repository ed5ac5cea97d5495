// SPDX-License-Identifier: MIT
// curio/io/little_endian.hpp: numbers as little-endian bytes, whatever the host, for every
// binary file and message curio writes (nn blobs, the training state, the trainer's messages
// between MPI ranks), so that a file written on one machine reads the same on any other.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include <curio/errors.hpp>

namespace curio {

/// Appends the low `bytes` bytes of `x`, least significant first.
inline void append_le(std::string& out, uint64_t x, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((x >> (8 * i)) & 0xff));
}

/// `bytes` after its length as a u64: a string field that reads back with
/// LittleEndianCursor::sized().
inline void append_le_sized(std::string& out, const std::string& bytes) {
  append_le(out, bytes.size(), 8);
  out += bytes;
}

/// The `bytes`-byte little-endian number at `p`.
inline uint64_t load_le(const char* p, int bytes) {
  uint64_t x = 0;
  for (int i = bytes - 1; i >= 0; --i) x = (x << 8) | static_cast<uint8_t>(p[i]);
  return x;
}

/// A double as its IEEE-754 binary64 bit pattern, and back.
inline uint64_t double_bits(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}
inline double double_from_bits(uint64_t bits) {
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

/// Reads little-endian fields of `bytes` in order, from `begin`, each checked against the
/// end before it is read (never by position + n, which a corrupt 64-bit length would wrap
/// past the end). A read past the end throws curio::Error(`truncated`).
class LittleEndianCursor {
 public:
  /// `bytes` is read in place and must outlive the cursor.
  LittleEndianCursor(const std::string& bytes, std::string truncated, size_t begin = 0)
      : bytes_(bytes), truncated_(std::move(truncated)), at_(begin) {
    need(0);
  }
  LittleEndianCursor(std::string&&, std::string, size_t = 0) = delete;

  uint32_t u32() { return static_cast<uint32_t>(take(4)); }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  uint64_t u64() { return take(8); }
  double f64() { return double_from_bits(take(8)); }
  /// The next `n` bytes as they are.
  std::string raw(uint64_t n) {
    need(n);
    std::string s = bytes_.substr(at_, static_cast<size_t>(n));
    at_ += static_cast<size_t>(n);
    return s;
  }
  /// A field append_le_sized wrote: a u64 length, then that many bytes.
  std::string sized() { return raw(u64()); }
  void skip(uint64_t n) {
    need(n);
    at_ += static_cast<size_t>(n);
  }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  uint64_t take(int n) {
    need(static_cast<uint64_t>(n));
    const uint64_t x = load_le(bytes_.data() + at_, n);
    at_ += static_cast<size_t>(n);
    return x;
  }
  void need(uint64_t n) const {
    if (at_ > bytes_.size() || n > bytes_.size() - at_) throw Error(truncated_);
  }
  const std::string& bytes_;
  std::string truncated_;
  size_t at_;
};

}  // namespace curio
