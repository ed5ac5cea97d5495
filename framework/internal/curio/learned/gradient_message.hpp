// SPDX-License-Identifier: MIT
// curio/learned/gradient_message.hpp: one episode's gradient as bytes, for a batch that is
// played on several threads or MPI ranks and applied as one step (Policy::take_update,
// apply_updates). The message is a magic, the value count, then every parameter's gradient
// in parameter order, each value a little-endian IEEE double: bytes only the same network
// can take, and the same on every host.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#include <curio/errors.hpp>
#include <curio/io/little_endian.hpp>
#include <curio/nn/param.hpp>

namespace curio::learned {

inline constexpr char kGradientMagic[8] = {'C', 'U', 'R', 'I', 'O', 'G', 'R', 'D'};
inline constexpr size_t kGradientHeader = 16;  // the magic and the count

inline uint64_t gradient_values(const nn::ParameterSet& p) {
  uint64_t count = 0;
  for (const nn::Parameter* q : p) count += static_cast<uint64_t>(q->grad.size());
  return count;
}

/// The gradients `p` holds, as a message.
inline std::string encode_gradient(const nn::ParameterSet& p) {
  const uint64_t count = gradient_values(p);
  std::string out(kGradientMagic, 8);
  out.reserve(kGradientHeader + count * 8);
  append_le(out, count, 8);
  for (const nn::Parameter* q : p)
    for (Eigen::Index i = 0; i < q->grad.size(); ++i)
      append_le(out, double_bits(q->grad.data()[i]), 8);
  return out;
}

/// Throws curio::Error unless `bytes` is a gradient message for a network shaped as `p`.
inline void check_gradient(const nn::ParameterSet& p, const std::string& bytes) {
  if (bytes.size() < kGradientHeader || std::memcmp(bytes.data(), kGradientMagic, 8) != 0)
    throw Error("learned policy: an update that is not a learned-policy gradient");
  const uint64_t count = load_le(bytes.data() + 8, 8), expected = gradient_values(p);
  if (count != expected || (bytes.size() - kGradientHeader) / 8 != count ||
      (bytes.size() - kGradientHeader) % 8 != 0)
    throw Error("learned policy: an update of " + std::to_string(count) +
                " values for a network of " + std::to_string(expected));
}

/// Adds a checked message's gradient to `p`'s (`first`: replaces them).
inline void add_gradient(const nn::ParameterSet& p, const std::string& bytes, bool first) {
  const char* at = bytes.data() + kGradientHeader;
  for (nn::Parameter* q : p)
    for (Eigen::Index i = 0; i < q->grad.size(); ++i, at += 8) {
      const double g = double_from_bits(load_le(at, 8));
      q->grad.data()[i] = first ? g : q->grad.data()[i] + g;
    }
}

}  // namespace curio::learned
