// SPDX-License-Identifier: MIT
// curio/nn/adam.hpp: the Adam optimiser (bias-corrected), with resettable, saveable state.
#pragma once

#include <cstdint>
#include <vector>

#include <curio/nn/param.hpp>

namespace curio::nn {

/// Adam's constants (Kingma & Ba 2015). weight_decay is classic coupled L2: g += wd * value
/// before the moment updates (as torch.optim.Adam's weight_decay), applied to every parameter
/// the optimiser steps.
struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double weight_decay = 0.0;
};

/// Adam over an ordered ParameterSet. The optimiser holds the moments by position, not
/// pointers, so the layers may be moved; pass the same set (same order and shapes) to every
/// step. Moments are sized on the first step after construction or reset().
class Adam {
 public:
  Adam() = default;
  explicit Adam(AdamOptions options) : options_(options) {}

  /// One update from the gradients now in `params` (it does not clear them), with step size
  /// `learning_rate` (settable per step, e.g. decayed per image):
  ///   m = b1 m + (1-b1) g;  v = b2 v + (1-b2) g^2;
  ///   value -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)
  /// Throws curio::Error if the set's layout changed since the moments were sized.
  void step(const ParameterSet& params, double learning_rate);

  /// Forgets the moments and the step count (start of an episode / fresh optimiser).
  void reset();

  int64_t steps() const { return t_; }
  const AdamOptions& options() const { return options_; }
  const std::vector<Matrix>& first_moments() const { return m_; }
  const std::vector<Matrix>& second_moments() const { return v_; }

  /// Replaces the whole state (used by checkpoint loading); m and v must have equal shapes.
  void set_state(AdamOptions options, int64_t steps, std::vector<Matrix> m, std::vector<Matrix> v);

 private:
  AdamOptions options_;
  int64_t t_ = 0;
  std::vector<Matrix> m_;
  std::vector<Matrix> v_;
};

}  // namespace curio::nn
