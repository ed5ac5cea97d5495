// SPDX-License-Identifier: MIT
// What a network of the learned policy is built from and exchanges per round: its
// configuration, what it sees (RoundInput, SpatialFacts), and what it outputs (pi over slots,
// rho over reference candidates, the use-reference probability, two values) with the action
// taken. The networks (curio_net.hpp, paper_net.hpp) and the loss (a2c_loss.hpp) share it.
//
// Slots: K objects x C concepts, slot = k * C + a. Per slot the paper's 8 channels are
//   [H(p)/log n, loc_x, loc_y, last target, last reference, used a reference, target answer
//    valid, reference answer valid], then the optional spatial (2) and source (1) channels.
#pragma once

#include <string>
#include <vector>

#include <curio/box.hpp>
#include <curio/nn/param.hpp>
#include <curio/spatial.hpp>

namespace curio::learned {

using nn::Matrix;
using nn::Vector;

/// The paper's input channels per (object, concept) slot.
inline constexpr int kPaperChannels = 8;
/// Object-level spatial channels added when NetConfig::spatial_inputs.
inline constexpr int kSpatialChannels = 2;

/// Which network computes the scores (docs/learned_policy.md compares them).
enum class Architecture {
  kCurio,  ///< per-slot LSTM with shared weights, self-weighted row-normalised convolutions
  kPaper,  ///< the paper's appendix network: per-object LSTM, z' = relu(sum_j alpha_ij W z_j)
};

/// Which one-hot entries cannot be targets.
enum class Mask {
  kNone,      ///< every entry is choosable; the network must learn to avoid known ones
  kAnswered,  ///< entries the Oracle answered; beliefs from the visual system stay choosable
  kAll,       ///< every one-hot entry
};

/// Architecture choices; a checkpoint records them and refuses a network built otherwise.
struct NetConfig {
  Architecture architecture = Architecture::kCurio;
  int hidden = 64;           ///< LSTM units per object at 4 concepts; S = hidden / 4 per slot
  int target_width = 16;     ///< width of the target branch's convolutions and MLP
  int reference_width = 64;  ///< width of the reference and use branches' convolutions
  Mask mask = Mask::kAll;    ///< which one-hot entries get probability 0 as targets
  /// Adds a slot channel: the entry is one-hot from the visual system (f_v), not from an
  /// answer, so that the network can learn when to verify what it saw.
  bool source_input = false;
  /// Adds the spatial facts of the graph's edges: per object, "has an absolute position
  /// word" and the best reliability of a reference it is the closest to; per reference
  /// candidate, "the target is the closest thing in its relation to it".
  bool spatial_inputs = true;
  /// Concepts per object the paper network is built for (its LSTM is K x (8 C) -> K x (C S));
  /// the curio network serves any number and ignores it.
  int concepts = 4;
  /// The paper network with a self term in every graph convolution,
  /// z' = relu(W_s z_i + sum_j alpha_ij W z_j): without it every node of a layer is a
  /// weighted mean of the same rows (alpha >= exp(-1)), so objects become indistinguishable
  /// (docs/learned_policy.md). Ignored by the curio network, which always has one.
  bool self_weight = false;
  int slot_width() const { return hidden / 4; }
  int channels() const {
    return kPaperChannels + (spatial_inputs ? kSpatialChannels : 0) + (source_input ? 1 : 0);
  }
  int pair_features() const { return spatial_inputs ? 2 : 1; }
  int reference_input() const { return 4 * slot_width() + pair_features(); }
};

inline const char* architecture_name(Architecture a) {
  return a == Architecture::kPaper ? "paper" : "curio";
}

/// What the network sees of round t besides its own recurrent state.
struct RoundInput {
  const Matrix* entropy = nullptr;  ///< K x C normalised entropies H(p_k^a) / log n_a
  int last_target_slot = -1;        ///< k * C + a of round t-1, or -1
  int last_reference = -1;          ///< reference object of round t-1, or -1
  bool last_valid = false;          ///< the Oracle answered round t-1
  /// K x C, 1 where the entry is one-hot from the visual system (needed with
  /// NetConfig::source_input or Mask::kAnswered).
  const Matrix* from_vision = nullptr;
};

/// Spatial facts of one image's boxes (the graph's edges, "trivially recognizable from
/// bounding box coordinates" in the paper), for NetConfig::spatial_inputs.
struct SpatialFacts {
  Vector extreme;  ///< K: 1 when the object has an absolute position word (P)
  Matrix closest;  ///< K x K: (k, j) = 1 when k is the closest thing in R(k, j) to j (L)
};

/// The composer's P and L words (curio/spatial.hpp) for every object and pair.
inline void spatial_facts(const std::vector<Box>& boxes, double width, double height,
                          SpatialFacts& out) {
  const int k = static_cast<int>(boxes.size());
  out.extreme.resize(k);
  out.closest.setZero(k, k);
  for (int i = 0; i < k; ++i) {
    out.extreme(i) = absolute_position(boxes, i) != Position::none ? 1.0 : 0.0;
    for (int j = 0; j < k; ++j)
      if (j != i) {
        const Relation r = relation_between(boxes[i], boxes[j], width, height);
        out.closest(i, j) = is_closest_in_relation(boxes, i, j, r) ? 1.0 : 0.0;
      }
  }
}

/// The actions taken in one round (slot = k * C + a; reference -1 when none).
struct RoundAction {
  int slot = 0;
  bool use_reference = false;
  int reference = -1;
};

/// What a network outputs for one round, and what was done with it.
struct RoundOutputs {
  Vector pi;  ///< target distribution over the K x C slots (0 on masked slots)
  std::vector<unsigned char> choosable;  ///< per slot: may be picked (NetConfig::mask)
  int num_choosable = 0;
  double v_target = 0.0;
  bool has_reference = false;  ///< the reference branch ran (K > 1)
  Vector rho;                  ///< reference distribution over the K-1 candidates
  double p_use = 0.0, logit_use = 0.0, v_reference = 0.0;
  int ref_target_slot = -1;  ///< target slot the reference branch was run for
  RoundAction action;
  double reward = 0.0;
};

}  // namespace curio::learned
