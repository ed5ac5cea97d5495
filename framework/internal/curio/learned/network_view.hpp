// SPDX-License-Identifier: MIT
// curio/learned/network_view.hpp: what a PolicyNetwork sees of a dialog (policy_io.hpp's
// inputs) built from what a Policy is given: at an image's first round its boxes (normalised
// corners, centres, the spatial facts), each round the memory's normalised entropies, the
// source channel and the previous question. The `learned` plug-in acts through it, and so
// does any tool that drives the network itself (curio-bench's over-smoothing diagnostic).
#pragma once

#include <curio/nn/sampling.hpp>
#include <curio/policy.hpp>
#include <curio/policy_util.hpp>

#include "learned_net.hpp"

namespace curio::learned {

class NetworkView {
 public:
  /// Starts `net` on the image of `s` (its boxes and the memory's concepts); `training`:
  /// the rounds keep what the backward pass needs.
  void begin_image(PolicyNetwork& net, const RoundState& s, bool training) {
    const std::vector<Box>& boxes = *s.boxes;
    objects_ = static_cast<int>(boxes.size());
    concepts_ = s.memory->num_concepts();
    const double w = s.image_width > 0 ? s.image_width : 1.0;
    const double h = s.image_height > 0 ? s.image_height : 1.0;
    box_rows_.resize(objects_, 4);
    centres_.resize(objects_, 2);
    for (int k = 0; k < objects_; ++k) {
      const Box& b = boxes[k];
      box_rows_(k, 0) = b.x1 / w;
      box_rows_(k, 1) = b.y1 / h;
      box_rows_(k, 2) = b.x2 / w;
      box_rows_(k, 3) = b.y2 / h;
      centres_(k, 0) = b.center_x();
      centres_(k, 1) = b.center_y();
    }
    entropy_.resize(objects_, concepts_);
    from_vision_.resize(objects_, concepts_);
    if (net.config().spatial_inputs) spatial_facts(boxes, w, h, facts_);
    net.begin_image(box_rows_, centres_, concepts_, training, s.budget, &facts_);
    last_slot_ = last_reference_ = -1;
    last_valid_ = false;
  }

  /// The target branch on this round's memory.
  RoundOutputs& forward_target(PolicyNetwork& net, const GraphMemory& m) {
    for (int k = 0; k < objects_; ++k)
      for (int a = 0; a < concepts_; ++a) {
        entropy_(k, a) = normalized_entropy(m, k, a);
        from_vision_(k, a) = m.source(k, a) == BeliefSource::bottom_up ? 1.0 : 0.0;
      }
    const RoundInput in{&entropy_, last_slot_, last_reference_, last_valid_, &from_vision_};
    return net.forward_target(in);
  }

  /// What round t asked and whether the Oracle answered it: round t + 1's inputs.
  void observe(const RoundAction& asked, bool answered) {
    last_slot_ = asked.slot;
    last_reference_ = asked.reference;
    last_valid_ = answered;
  }

  int objects() const { return objects_; }
  int concepts() const { return concepts_; }
  /// This round's normalised entropies (0: the entry is one-hot).
  const Matrix& entropy() const { return entropy_; }

 private:
  int objects_ = 0, concepts_ = 0;
  int last_slot_ = -1, last_reference_ = -1;
  bool last_valid_ = false;
  Matrix box_rows_, centres_, entropy_, from_vision_;
  SpatialFacts facts_;
};

/// The greedy action of a round whose target branch gave `r`: the most probable slot and, when
/// there are other objects, a reference when p_use >= 1/2 (the most probable one).
inline RoundAction greedy_action(PolicyNetwork& net, RoundOutputs& r, int objects, int concepts) {
  RoundAction act;
  act.slot = nn::argmax(r.pi);
  if (objects > 1) {
    net.forward_reference(act.slot);
    act.use_reference = r.p_use >= 0.5;
    if (act.use_reference)
      act.reference = PolicyNetwork::candidate_object(nn::argmax(r.rho), act.slot / concepts);
  }
  return act;
}

}  // namespace curio::learned
