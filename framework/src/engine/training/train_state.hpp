// SPDX-License-Identifier: MIT
// training/train_state.hpp: train_state.bin, everything the remaining episodes of a training
// depend on, so that a killed training resumes exactly (private to the trainer).
#pragma once

#include <cstdint>
#include <string>

namespace curio {

/// The resumable state of a training.
struct TrainState {
  std::string config_hash;
  uint32_t episodes_done = 0;
  double best_validation = -1.0;
  int32_t best_episode = -1;
  std::string policy_state;
  std::string best_policy_state;
  std::string curves;  ///< training_curves.csv so far
  /// A validation still running (in the background) when this state was written: the
  /// episode it belongs to (-1: none) and the policy state it validates. A resumed run
  /// runs it again; its result is the same.
  int32_t pending_episode = -1;
  std::string pending_state;
};

/// The file's bytes: "CURIOTRN", u32 version, the fields in the order above (u32 and i32
/// as 4 bytes, the double as its 8 IEEE-754 bytes, each string as a u64 length and its
/// bytes), all little-endian, then the SHA-256 of every byte before it in 64 hex digits.
std::string encode_train_state(const TrainState& st);

/// Reads encode_train_state's bytes; throws curio::Error naming `path` for another file, an
/// other version, a checksum that does not match (a flipped bit anywhere), a truncation or
/// trailing bytes.
TrainState decode_train_state(const std::string& bytes, const std::string& path);

}  // namespace curio
