// SPDX-License-Identifier: MIT
// Versioned little-endian blobs: magic, version, kind, payload, FNV-1a checksum.
#include <curio/nn/serialize.hpp>

#include <cmath>
#include <cstring>

#include <curio/errors.hpp>
#include <curio/io/little_endian.hpp>
#include <curio/io/number_text.hpp>

namespace curio::nn {
namespace {

constexpr size_t kHeaderBytes = sizeof(kMagic) + 4;  // magic + version
// No weight or optimiser moment of a network that trained is anywhere near this.
constexpr double kMaxStoredMagnitude = 1e30;  // Adam's second moments are squared gradients
constexpr size_t kChecksumBytes = 8;

uint64_t fnv1a(const char* data, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

ByteWriter::ByteWriter(const std::string& kind) {
  bytes_.append(kMagic, sizeof(kMagic));
  u32(kFormatVersion);
  str(kind);
}

void ByteWriter::u32(uint32_t x) { append_le(bytes_, x, 4); }
void ByteWriter::u64(uint64_t x) { append_le(bytes_, x, 8); }

void ByteWriter::f64(double x) { u64(double_bits(x)); }

void ByteWriter::str(const std::string& s) {
  u32(static_cast<uint32_t>(s.size()));
  bytes_.append(s);
}

void ByteWriter::matrix(const Matrix& m) {
  u32(static_cast<uint32_t>(m.rows()));
  u32(static_cast<uint32_t>(m.cols()));
  bytes_.reserve(bytes_.size() + 8 * static_cast<size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.size(); ++i) f64(m.data()[i]);
}

std::string ByteWriter::finish() {
  u64(fnv1a(bytes_.data(), bytes_.size()));
  std::string out;
  out.swap(bytes_);
  return out;
}

ByteReader::ByteReader(const std::string& bytes, const std::string& expected_kind, std::string what)
    : bytes_(bytes), what_(std::move(what)) {
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    fail("not a curio nn file (bad magic)");
  if (bytes.size() < kHeaderBytes + kChecksumBytes)
    fail("file is truncated (" + std::to_string(bytes.size()) + " bytes)");
  const uint32_t version = static_cast<uint32_t>(load_le(bytes.data() + sizeof(kMagic), 4));
  if (version != kFormatVersion)
    fail("format version " + std::to_string(version) + " is not supported (this build reads " +
         std::to_string(kFormatVersion) + ")");
  end_ = bytes.size() - kChecksumBytes;
  const uint64_t stored = load_le(bytes.data() + end_, 8);
  if (stored != fnv1a(bytes.data(), end_))
    fail("checksum mismatch: the file is corrupted or truncated");
  pos_ = kHeaderBytes;
  const std::string kind = str();
  if (kind != expected_kind) fail("holds '" + kind + "', expected '" + expected_kind + "'");
}

void ByteReader::fail(const std::string& message) const { throw Error(what_ + ": " + message); }

void ByteReader::need(size_t n) const {
  if (n > end_ - pos_)
    fail("unexpected end of data at byte " + std::to_string(pos_) + " (needed " +
         std::to_string(n) + " more)");
}

uint8_t ByteReader::u8() {
  need(1);
  return static_cast<uint8_t>(bytes_[pos_++]);
}

uint32_t ByteReader::u32() {
  need(4);
  const uint32_t x = static_cast<uint32_t>(load_le(bytes_.data() + pos_, 4));
  pos_ += 4;
  return x;
}

uint64_t ByteReader::u64() {
  need(8);
  const uint64_t x = load_le(bytes_.data() + pos_, 8);
  pos_ += 8;
  return x;
}

double ByteReader::f64() { return double_from_bits(u64()); }

std::string ByteReader::str() {
  const uint32_t n = u32();
  need(n);
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

Matrix ByteReader::matrix() {
  const uint32_t rows = u32();
  const uint32_t cols = u32();
  const uint64_t count = static_cast<uint64_t>(rows) * cols;
  // Check the size before allocating, so a corrupt shape cannot ask for gigabytes.
  if (count > (end_ - pos_) / 8)
    fail("matrix of " + std::to_string(rows) + " x " + std::to_string(cols) +
         " runs past the end of the data");
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    const double x = f64();
    // A weight that is NaN, infinite or astronomically large passes the checksum when it
    // was written that way, and would make every later output the same nonsense.
    if (!std::isfinite(x) || std::fabs(x) > kMaxStoredMagnitude)
      fail("matrix of " + std::to_string(rows) + " x " + std::to_string(cols) + " holds " +
           format_shortest(x) + " at entry " + std::to_string(i) +
           " (every stored value must be finite and at most 1e30 in magnitude)");
    m.data()[i] = x;
  }
  return m;
}

void ByteReader::expect_end() const {
  if (pos_ != end_)
    fail(std::to_string(end_ - pos_) + " unexpected bytes after the data (format mismatch)");
}

void write_parameters(ByteWriter& w, const ParameterSet& params) {
  w.u32(static_cast<uint32_t>(params.size()));
  for (const Parameter* p : params) {
    w.str(p->name);
    w.matrix(p->value);
  }
}

namespace {

// Reads a parameter section into fresh matrices, checking it against `params`.
std::vector<Matrix> read_parameter_values(ByteReader& r, const ParameterSet& params) {
  const uint32_t n = r.u32();
  if (n != static_cast<uint32_t>(params.size()))
    r.fail("holds " + std::to_string(n) + " parameters, expected " + std::to_string(params.size()));
  std::vector<Matrix> values;
  values.reserve(n);
  for (int i = 0; i < params.size(); ++i) {
    const std::string name = r.str();
    const Parameter& p = params[i];
    if (name != p.name)
      r.fail("parameter " + std::to_string(i) + " is '" + name + "', expected '" + p.name + "'");
    Matrix m = r.matrix();
    if (m.rows() != p.value.rows() || m.cols() != p.value.cols())
      r.fail("parameter '" + name + "' is " + std::to_string(m.rows()) + " x " +
             std::to_string(m.cols()) + ", expected " + std::to_string(p.value.rows()) + " x " +
             std::to_string(p.value.cols()));
    values.push_back(std::move(m));
  }
  return values;
}

struct AdamBlob {
  AdamOptions options;
  int64_t steps = 0;
  std::vector<Matrix> m, v;
};

AdamBlob read_adam_blob(ByteReader& r) {
  AdamBlob b;
  b.options.beta1 = r.f64();
  b.options.beta2 = r.f64();
  b.options.epsilon = r.f64();
  b.options.weight_decay = r.f64();
  b.steps = r.i64();
  const uint32_t n = r.u32();
  if (n > 1u << 20) r.fail("implausible Adam state of " + std::to_string(n) + " tensors");
  for (uint32_t i = 0; i < n; ++i) {
    b.m.push_back(r.matrix());
    b.v.push_back(r.matrix());
    if (b.m.back().rows() != b.v.back().rows() || b.m.back().cols() != b.v.back().cols())
      r.fail("Adam moments of tensor " + std::to_string(i) + " differ in shape");
  }
  return b;
}

}  // namespace

void read_parameters(ByteReader& r, const ParameterSet& params) {
  std::vector<Matrix> values = read_parameter_values(r, params);
  for (int i = 0; i < params.size(); ++i)
    params[i].value = std::move(values[static_cast<size_t>(i)]);
}

void write_adam(ByteWriter& w, const Adam& adam) {
  const AdamOptions& o = adam.options();
  w.f64(o.beta1);
  w.f64(o.beta2);
  w.f64(o.epsilon);
  w.f64(o.weight_decay);
  w.i64(adam.steps());
  w.u32(static_cast<uint32_t>(adam.first_moments().size()));
  for (size_t i = 0; i < adam.first_moments().size(); ++i) {
    w.matrix(adam.first_moments()[i]);
    w.matrix(adam.second_moments()[i]);
  }
}

void read_adam(ByteReader& r, Adam& adam) {
  AdamBlob b = read_adam_blob(r);
  adam.set_state(b.options, b.steps, std::move(b.m), std::move(b.v));
}

void write_rng(ByteWriter& w, const Rng& rng) {
  const Rng::State s = rng.state();
  for (uint64_t word : s.s) w.u64(word);
  w.u8(s.has_spare_normal ? 1 : 0);
  w.f64(s.spare_normal);
}

void read_rng(ByteReader& r, Rng& rng) {
  Rng::State s;
  for (uint64_t& word : s.s) word = r.u64();
  s.has_spare_normal = r.u8() != 0;
  s.spare_normal = r.f64();
  rng.set_state(s);
}

std::string save_parameters(const ParameterSet& params, const Adam* adam) {
  ByteWriter w("parameters");
  write_parameters(w, params);
  w.u8(adam != nullptr ? 1 : 0);
  if (adam != nullptr) write_adam(w, *adam);
  return w.finish();
}

void load_parameters(const std::string& bytes, const ParameterSet& params, Adam* adam) {
  ByteReader r(bytes, "parameters", "nn parameters");
  std::vector<Matrix> values = read_parameter_values(r, params);
  const bool has_adam = r.u8() != 0;
  AdamBlob blob;
  if (has_adam) blob = read_adam_blob(r);
  r.expect_end();
  if (adam != nullptr && !has_adam) r.fail("holds no Adam state, but one was requested");
  if (adam != nullptr && !blob.m.empty()) {
    if (blob.m.size() != static_cast<size_t>(params.size()))
      r.fail("Adam state is for " + std::to_string(blob.m.size()) + " tensors, expected " +
             std::to_string(params.size()));
    for (int i = 0; i < params.size(); ++i)
      if (blob.m[static_cast<size_t>(i)].rows() != params[i].value.rows() ||
          blob.m[static_cast<size_t>(i)].cols() != params[i].value.cols())
        r.fail("Adam state of '" + params[i].name + "' has the wrong shape");
  }
  // Everything checked: commit.
  for (int i = 0; i < params.size(); ++i)
    params[i].value = std::move(values[static_cast<size_t>(i)]);
  if (adam != nullptr)
    adam->set_state(blob.options, blob.steps, std::move(blob.m), std::move(blob.v));
}

}  // namespace curio::nn
