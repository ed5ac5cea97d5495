// SPDX-License-Identifier: MIT
// Fuzzes the binary state readers: the learned policy's checkpoint
// (curio::learned::load_checkpoint, which its load_state, `params.checkpoint` and curio-train
// --resume read), the curio::nn blob reader under it (nn::load_parameters, serialize.hpp), and the
// trainer's train_state.bin decoder (curio::check_train_state, trainer.hpp).
//
// Every input goes to each reader as given and once more with its checksum made right (the
// last 8 bytes: FNV-1a of a curio::nn blob; the last 64: SHA-256 hex of a training state):
// otherwise almost every mutation would stop at the checksum check and the payload parsers
// behind it would never be reached.
//
// Besides crashes and non-curio exceptions, findings are broken documented properties:
// a rejected checkpoint changes nothing (save_state() is the same before and after), what
// an accepted one saves reads back to the same state, and check_train_state accepts only
// "a complete, uncorrupted state" (checked against a strict reading of encode()'s layout).
#include <cstring>
#include <memory>
#include <string>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/training/trainer.hpp>
#include <curio/nn/serialize.hpp>

#include "fuzz_util.hpp"
#include "learned_fixture.hpp"

namespace {

namespace fz = curio::fuzz;

// The curio::nn envelope's checksum: FNV-1a 64 of every byte before it, little-endian.
std::string with_checksum(std::string bytes) {
  if (bytes.size() < 8) return bytes;
  const size_t end = bytes.size() - 8;
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < end; ++i) {
    h ^= static_cast<uint8_t>(bytes[i]);
    h *= 0x100000001b3ull;
  }
  for (int i = 0; i < 8; ++i) bytes[end + i] = static_cast<char>((h >> (8 * i)) & 0xff);
  return bytes;
}

// train_state.bin with its trailer recomputed: SHA-256 (hex) of every byte before it.
std::string with_sha256(const std::string& bytes) {
  if (bytes.size() < 64) return bytes;
  const std::string body = bytes.substr(0, bytes.size() - 64);
  return body + curio::sha256_hex(body);
}

// encode()'s layout (trainer.cpp), read with every length checked against what is left:
// magic, u32 version, bytes config hash, u32 episodes, f64 + i32, then three bytes fields,
// where bytes = u64 length + that many bytes. True when the body is exactly that.
bool strict_train_state(const std::string& file) {
  if (file.size() < 64) return false;
  const std::string s = file.substr(0, file.size() - 64);
  size_t at = 0;
  auto take = [&](size_t n) {
    if (n > s.size() - at) return false;
    at += n;
    return true;
  };
  auto field = [&] {
    if (s.size() - at < 8) return false;
    uint64_t n;
    std::memcpy(&n, s.data() + at, 8);
    at += 8;
    return take(n);
  };
  return s.compare(0, 8, "CURIOTRN") == 0 && take(8) && take(4) && field() && take(4) && take(12) &&
         field() && field() && field() && at == s.size();
}

void check_train_state(const std::string& bytes) {
  const bool ok = fz::expect_curio_errors(
      "check_train_state", [&] { curio::check_train_state(bytes, "fuzz/train_state.bin"); });
  if (ok)
    fz::check(strict_train_state(bytes),
              "check_train_state accepted a state whose lengths do not add up");
}

curio::learned::TrainedState& learned_state() {
  static curio::learned::TrainedState* s =
      new curio::learned::TrainedState(fz::small_learned_state());
  return *s;
}

void load_checkpoint(const std::string& bytes) {
  curio::learned::TrainedState& s = learned_state();
  const std::string before = curio::learned::save_checkpoint(s);
  const bool ok = fz::expect_curio_errors("load_checkpoint",
                                          [&] { curio::learned::load_checkpoint(bytes, s); });
  if (!ok) {
    fz::check(curio::learned::save_checkpoint(s) == before,
              "a rejected checkpoint changed the state");
    return;
  }
  // What it saves now must load again and save the same (bytes may differ from the input:
  // a version-1 file is saved as the current version, any non-zero flag byte as 1).
  const std::string saved = curio::learned::save_checkpoint(s);
  fz::expect_curio_errors("load_checkpoint of its own save_checkpoint",
                          [&] { curio::learned::load_checkpoint(saved, s); });
  fz::check(curio::learned::save_checkpoint(s) == saved,
            "a saved checkpoint does not load back unchanged");
}

void load_parameters(const std::string& bytes) {
  static fz::SmallParameters* params = new fz::SmallParameters;
  curio::nn::Adam adam;
  fz::expect_curio_errors("nn::load_parameters",
                          [&] { curio::nn::load_parameters(bytes, params->set, &adam); });
  fz::expect_curio_errors("nn::load_parameters (no Adam)",
                          [&] { curio::nn::load_parameters(bytes, params->set, nullptr); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  const std::string fixed = with_checksum(raw);

  load_checkpoint(raw);
  if (fixed != raw) load_checkpoint(fixed);
  load_parameters(fixed);

  check_train_state(raw);
  const std::string sealed = with_sha256(raw);
  if (sealed != raw) check_train_state(sealed);
  return 0;
}
