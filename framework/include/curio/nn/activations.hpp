// SPDX-License-Identifier: MIT
// curio/nn/activations.hpp: element-wise nonlinearities and their backward passes.
#pragma once

#include <cmath>

#include <curio/nn/param.hpp>

namespace curio::nn {

/// Element-wise nonlinearity applied after a layer.
enum class Activation { kNone, kRelu, kTanh, kSigmoid };

/// y = act(y) in place.
void apply_activation(Activation act, Matrix& y);

/// Turns dL/dy into dL/d(pre-activation) in place, given y = act(pre) (the OUTPUT, which is
/// all that these four activations need: relu' = [y > 0], tanh' = 1 - y^2, sigmoid' = y(1-y)).
void activation_backward(Activation act, const Matrix& y, Matrix& dy);

/// Logistic function, overflow-safe for large |x|.
inline double sigmoid(double x) {
  if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
  const double e = std::exp(x);
  return e / (1.0 + e);
}

/// tanh(x) = 2 sigmoid(2x) - 1: one std::exp instead of std::tanh, about twice as fast with
/// glibc, and within a few ulp of 1 in absolute terms (all that gradients need).
inline double fast_tanh(double x) { return 2.0 * sigmoid(2.0 * x) - 1.0; }

}  // namespace curio::nn
