// SPDX-License-Identifier: MIT
// What fuzz_checkpoint and its seed generator share: the learned policy's network and Adam
// as its checkpoint holds them, at the plug-in's defaults except hidden = 4 (a checkpoint of
// 190 KB instead of 1 MB; the branch widths are fixed), and a two-tensor parameter set for
// the plain nn blob reader.
#pragma once

#include <string>

#include <curio/learned/checkpoint.hpp>

namespace curio::fuzz {

inline learned::TrainedState small_learned_state() {
  learned::NetConfig c;
  c.hidden = 4;
  return learned::initial_state(c, 1);
}

/// Parameters "a" (2 x 3) and "b" (1 x 1): small blobs, so mutations reach every field.
struct SmallParameters {
  nn::Parameter a{"a", 2, 3}, b{"b", 1, 1};
  nn::ParameterSet set;
  SmallParameters() {
    set.add(a);
    set.add(b);
    a.value << 1, 2, 3, 4, 5, 6;
    b.value << -0.5;
  }
};

}  // namespace curio::fuzz
