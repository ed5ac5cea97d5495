// SPDX-License-Identifier: MIT
// train_state.bin (training/train_state.hpp).
#include "engine/training/train_state.hpp"

#include <cstring>

#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/io/little_endian.hpp>

namespace curio {
namespace {

constexpr char kStateMagic[8] = {'C', 'U', 'R', 'I', 'O', 'T', 'R', 'N'};
// Version 2 appends a SHA-256 of every byte before it: a flipped bit anywhere is refused.
// Version 3 adds the validation still running when the state was written.
constexpr uint32_t kStateVersion = 3;
constexpr size_t kChecksumBytes = 64;  // hex digits

}  // namespace

std::string encode_train_state(const TrainState& st) {
  std::string s(kStateMagic, 8);
  append_le(s, kStateVersion, 4);
  append_le_sized(s, st.config_hash);
  append_le(s, st.episodes_done, 4);
  append_le(s, double_bits(st.best_validation), 8);
  append_le(s, static_cast<uint32_t>(st.best_episode), 4);
  append_le_sized(s, st.policy_state);
  append_le_sized(s, st.best_policy_state);
  append_le_sized(s, st.curves);
  append_le(s, static_cast<uint32_t>(st.pending_episode), 4);
  append_le_sized(s, st.pending_state);
  return s + sha256_hex(s);
}

TrainState decode_train_state(const std::string& file, const std::string& path) {
  if (file.size() < 12 + kChecksumBytes || std::memcmp(file.data(), kStateMagic, 8) != 0)
    throw Error(path + ": not a curio training state");
  if (const auto v = static_cast<uint32_t>(load_le(file.data() + 8, 4)); v != kStateVersion)
    throw Error(path + ": training state version " + std::to_string(v) + ", this curio reads " +
                std::to_string(kStateVersion) + "; start afresh without --resume");
  const std::string s = file.substr(0, file.size() - kChecksumBytes);
  if (sha256_hex(s) != file.substr(file.size() - kChecksumBytes))
    throw Error(path + ": checksum mismatch: the training state is corrupted or truncated");
  LittleEndianCursor in(s, path + ": truncated training state", 12);
  TrainState st;
  st.config_hash = in.sized();
  st.episodes_done = in.u32();
  st.best_validation = in.f64();
  st.best_episode = in.i32();
  st.policy_state = in.sized();
  st.best_policy_state = in.sized();
  st.curves = in.sized();
  st.pending_episode = in.i32();
  st.pending_state = in.sized();
  if (!in.at_end()) throw Error(path + ": trailing bytes after the training state");
  return st;
}

}  // namespace curio
