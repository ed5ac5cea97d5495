// SPDX-License-Identifier: MIT
// Writes the seed corpus of fuzz_checkpoint into the directory given as argv[1]:
//   fuzz_make_checkpoint_seeds fuzz/corpus/fuzz_checkpoint
// A valid learned-policy checkpoint (current and version-1 payload) of the network
// fuzz_checkpoint configures, curio::nn "parameters" blobs with and without Adam state,
// a train_state.bin in the trainer's layout (framework/src/engine/training/trainer.cpp, encode()),
// and truncated copies.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <curio/engine/files/file_util.hpp>
#include <curio/nn/serialize.hpp>

#include "learned_fixture.hpp"

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
}

// train_state.bin as trainer.cpp's encode() writes it (host byte order, as there), then the
// SHA-256 (hex) of those bytes.
std::string train_state(const std::string& policy_state, const std::string& curves) {
  auto u32 = [](std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  auto bytes = [](std::string& s, const std::string& b) {
    const uint64_t n = b.size();
    s.append(reinterpret_cast<const char*>(&n), 8);
    s += b;
  };
  std::string s("CURIOTRN", 8);
  u32(s, 2);                     // trainer.cpp's kStateVersion
  bytes(s, "0123456789abcdef");  // config hash
  u32(s, 3);                     // episodes done
  const double best_validation = 0.25;
  const int32_t best_episode = 2;
  s.append(reinterpret_cast<const char*>(&best_validation), 8);
  s.append(reinterpret_cast<const char*>(&best_episode), 4);
  bytes(s, policy_state);
  bytes(s, policy_state);
  bytes(s, curves);
  return s + curio::sha256_hex(s);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output directory>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);

  const curio::learned::TrainedState policy = curio::fuzz::small_learned_state();
  const std::string v2 = curio::learned::save_checkpoint(policy);
  write(out / "learned_v2.ckpt", v2);
  write(out / "learned_v2_truncated.ckpt", v2.substr(0, 4096));

  // Version 1: the same without the source_input byte.
  curio::nn::ByteWriter w(curio::learned::kCheckpointKind);
  w.u32(1);
  w.u32(4);
  w.u32(static_cast<uint32_t>(policy.net->config().target_width));
  w.u32(static_cast<uint32_t>(policy.net->config().reference_width));
  w.u8(1);
  w.i64(0);
  curio::nn::write_parameters(w, policy.net->parameters());
  curio::nn::write_adam(w, curio::nn::Adam());
  write(out / "learned_v1.ckpt", w.finish());

  curio::fuzz::SmallParameters small;
  curio::nn::Adam adam;
  small.set.zero_grad();
  small.a.grad.setConstant(0.1);
  adam.step(small.set, 0.01);  // so that the blob carries Adam moments
  write(out / "parameters_adam.bin", curio::nn::save_parameters(small.set, &adam));
  const std::string plain = curio::nn::save_parameters(small.set);
  write(out / "parameters.bin", plain);

  // The decoder does not parse the policy states inside, so a small blob stands in.
  const std::string state = train_state(plain, "episode,reward\n0,0.5\n1,0.75\n");
  write(out / "train_state.bin", state);
  write(out / "train_state_truncated.bin", state.substr(0, 40));
  return 0;
}
