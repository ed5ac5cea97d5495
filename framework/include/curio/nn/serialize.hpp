// SPDX-License-Identifier: MIT
// curio/nn/serialize.hpp: versioned little-endian binary files of parameter sets and Adam state.
#pragma once

#include <cstdint>
#include <string>

#include <curio/nn/adam.hpp>
#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

namespace curio::nn {

/// Layout of every curio::nn blob (all integers and doubles little-endian, whatever the host):
///   8 bytes magic "CURIONN\n" | u32 format version | string kind | payload | u64 checksum
/// where string = u32 byte count + bytes, and the checksum is FNV-1a 64 over every byte before
/// it. The kind names what the payload is ("parameters", "attribute_heads", ...), so a file of
/// one kind is never read as another.
inline constexpr char kMagic[8] = {'C', 'U', 'R', 'I', 'O', 'N', 'N', '\n'};
inline constexpr uint32_t kFormatVersion = 1;

/// Builds a blob: construct with its kind, write the payload, then finish().
class ByteWriter {
 public:
  explicit ByteWriter(const std::string& kind);

  void u8(uint8_t x) { bytes_.push_back(static_cast<char>(x)); }
  void u32(uint32_t x);
  void u64(uint64_t x);
  void i64(int64_t x) { u64(static_cast<uint64_t>(x)); }
  void f64(double x);
  void str(const std::string& s);
  /// u32 rows, u32 cols, then the values column by column.
  void matrix(const Matrix& m);

  /// Appends the checksum and returns the blob; the writer is empty afterwards.
  std::string finish();

 private:
  std::string bytes_;
};

/// Reads a blob. The constructor checks, in order, the magic, the version, the checksum and
/// the kind, and throws curio::Error with a message saying which failed ("<what>: not a
/// curio nn file", "<what>: format version 7 is not supported (this build reads 1)",
/// "<what>: checksum mismatch: the file is corrupted or truncated", ...). `what` names the
/// thing being loaded, for those messages. Reads past the payload throw too.
class ByteReader {
 public:
  /// `bytes` is read in place and must outlive the reader (hence no temporaries).
  ByteReader(const std::string& bytes, const std::string& expected_kind, std::string what);
  ByteReader(std::string&& bytes, const std::string& expected_kind, std::string what) = delete;

  uint8_t u8();
  uint32_t u32();
  uint64_t u64();
  int64_t i64() { return static_cast<int64_t>(u64()); }
  double f64();
  std::string str();
  Matrix matrix();
  /// Throws unless the whole payload has been read (trailing garbage = a format mismatch).
  void expect_end() const;
  /// Throws curio::Error("<what>: <message>").
  [[noreturn]] void fail(const std::string& message) const;

 private:
  void need(size_t n) const;
  const std::string& bytes_;
  size_t pos_ = 0;
  size_t end_ = 0;  // start of the checksum
  std::string what_;
};

/// Payload pieces, for writers of composite blobs (e.g. AttributeHeads, a policy checkpoint).
/// Parameters are written with their names and shapes; read_parameters() checks both against
/// `params`, throws naming the first mismatch, and assigns only once the whole section has
/// been read. A composite reader that must be all-or-nothing across several sections reads
/// into a temporary object and swaps it in at the end (as AttributeHeads::load() does).
void write_parameters(ByteWriter& w, const ParameterSet& params);
void read_parameters(ByteReader& r, const ParameterSet& params);
void write_adam(ByteWriter& w, const Adam& adam);
void read_adam(ByteReader& r, Adam& adam);
void write_rng(ByteWriter& w, const Rng& rng);
void read_rng(ByteReader& r, Rng& rng);

/// A "parameters" blob: the parameter values and, when `adam` is given, the optimiser state.
std::string save_parameters(const ParameterSet& params, const Adam* adam = nullptr);
/// Loads a save_parameters() blob into `params` (names, order and shapes must match) and, when
/// `adam` is given, the optimiser state (an error if the blob has none). All or nothing: on
/// any error nothing is changed. Throws curio::Error.
void load_parameters(const std::string& bytes, const ParameterSet& params, Adam* adam = nullptr);

}  // namespace curio::nn
