// SPDX-License-Identifier: MIT
// curio/learned/checkpoint.hpp: the learned policy's checkpoint, a curio::nn blob of kind
// "learned_policy": the network's shape (hidden, branch widths, input channels, architecture,
// concepts), the number of updates taken, the parameters and Adam's state. A checkpoint
// written by another shape is refused with the param that would fix it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <curio/nn/adam.hpp>
#include <curio/nn/serialize.hpp>

#include "learned_net.hpp"

namespace curio::learned {

/// Checkpoint blob kind and payload version (inside the curio::nn blob envelope).
inline constexpr char kCheckpointKind[] = "learned_policy";
/// 2 added source_input (1 reads as off); 3 added the architecture and its concept count
/// (1 and 2 read as curio's network).
inline constexpr uint32_t kCheckpointVersion = 3;

/// What a policy trains: its network, Adam's moments, and how many steps it has taken.
struct TrainedState {
  std::unique_ptr<PolicyNetwork> net;
  nn::Adam adam;
  int64_t updates = 0;
};

/// A network of shape `c` with its weights drawn from `seed` (salted, so that the policy's
/// draws and its weights' never share a stream), an Adam that has taken no step.
inline TrainedState initial_state(const NetConfig& c, uint64_t seed) {
  TrainedState s;
  s.net = make_network(c);
  Rng init(seed ^ 0x6c6561726e6564ull);  // "learned"
  s.net->init(init);
  return s;
}

inline std::string save_checkpoint(const TrainedState& s) {
  nn::ByteWriter w(kCheckpointKind);
  w.u32(kCheckpointVersion);
  const NetConfig& c = s.net->config();
  w.u32(static_cast<uint32_t>(c.hidden));
  w.u32(static_cast<uint32_t>(c.target_width));
  w.u32(static_cast<uint32_t>(c.reference_width));
  w.u8(c.spatial_inputs ? 1 : 0);
  w.u8(c.source_input ? 1 : 0);
  // 0 curio, 1 the paper's network, 2 the paper's with self weights.
  w.u8(c.architecture == Architecture::kPaper ? (c.self_weight ? 2 : 1) : 0);
  w.u32(static_cast<uint32_t>(c.concepts));
  w.i64(s.updates);
  nn::write_parameters(w, s.net->parameters());
  nn::write_adam(w, s.adam);
  return w.finish();
}

/// Reads `bytes` into `s`, whose network must have the shape they were written by; throws
/// curio::Error naming the param to set otherwise, and changes nothing then.
inline void load_checkpoint(const std::string& bytes, TrainedState& s) {
  nn::ByteReader r(bytes, kCheckpointKind, "learned policy checkpoint");
  const uint32_t version = r.u32();
  if (version < 1 || version > kCheckpointVersion)
    r.fail("payload version " + std::to_string(version) +
           " is not supported (this build reads 1 to " + std::to_string(kCheckpointVersion) + ")");
  const NetConfig& c = s.net->config();
  const int hidden = static_cast<int>(r.u32());
  const int tw = static_cast<int>(r.u32());
  const int rw = static_cast<int>(r.u32());
  const bool spatial = r.u8() != 0;
  const bool source = version >= 2 && r.u8() != 0;
  const uint8_t arch_byte = version >= 3 ? r.u8() : 0;
  if (arch_byte > 2) r.fail("unknown architecture code " + std::to_string(arch_byte));
  const Architecture arch = arch_byte >= 1 ? Architecture::kPaper : Architecture::kCurio;
  const bool self_weight = arch_byte == 2;
  const uint32_t concepts = version >= 3 ? r.u32() : static_cast<uint32_t>(c.concepts);
  if (arch != c.architecture)
    r.fail(std::string("written by the ") + architecture_name(arch) +
           " network; set params.architecture to " + architecture_name(arch));
  if (arch == Architecture::kPaper && self_weight != c.self_weight)
    r.fail(std::string("written by a paper network ") + (self_weight ? "with" : "without") +
           " self weights; set params.self_weight to " + (self_weight ? "true" : "false"));
  if (arch == Architecture::kPaper && concepts != static_cast<uint32_t>(c.concepts))
    r.fail("written by a paper network for " + std::to_string(concepts) +
           " concepts; set params.concepts to " + std::to_string(concepts));
  if (hidden != c.hidden || tw != c.target_width || rw != c.reference_width)
    r.fail("written by a network with hidden " + std::to_string(hidden) + " (widths " +
           std::to_string(tw) + ", " + std::to_string(rw) + "), this one has hidden " +
           std::to_string(c.hidden) + "; set params.hidden to match");
  if (spatial != c.spatial_inputs)
    r.fail(std::string("written by a network ") + (spatial ? "with" : "without") +
           " spatial inputs; set params.spatial_inputs to " + (spatial ? "true" : "false"));
  if (source != c.source_input)
    r.fail(std::string("written by a network ") + (source ? "with" : "without") +
           " the source channel; set params.source_input to " + (source ? "true" : "false"));
  const int64_t updates = r.i64();
  // Read into copies first, so that a bad blob changes nothing.
  const std::unique_ptr<PolicyNetwork> scratch = make_network(c);
  nn::read_parameters(r, scratch->parameters());
  nn::Adam adam;
  nn::read_adam(r, adam);
  r.expect_end();
  const nn::ParameterSet& mine = s.net->parameters();
  for (int i = 0; i < mine.size(); ++i) mine[i].value = scratch->parameters()[i].value;
  s.adam = std::move(adam);
  s.updates = updates;
}

/// The number of updates a checkpoint records (its shape is not checked).
inline int64_t checkpoint_updates(const std::string& bytes) {
  nn::ByteReader r(bytes, kCheckpointKind, "learned policy checkpoint");
  const uint32_t version = r.u32();
  for (int i = 0; i < 3; ++i) r.u32();  // hidden and the branch widths
  r.u8();                               // spatial inputs
  if (version >= 2) r.u8();             // the source channel
  if (version >= 3) r.u8(), r.u32();    // the architecture and its concepts
  return r.i64();
}

}  // namespace curio::learned
