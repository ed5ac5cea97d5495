// SPDX-License-Identifier: MIT
// Element-wise nonlinearities and their backward passes.
#include <curio/nn/activations.hpp>

namespace curio::nn {

void apply_activation(Activation act, Matrix& y) {
  switch (act) {
    case Activation::kNone: return;
    case Activation::kRelu: y = y.cwiseMax(0.0); return;
    case Activation::kTanh: y = y.unaryExpr([](double v) { return fast_tanh(v); }); return;
    case Activation::kSigmoid: y = y.unaryExpr([](double v) { return sigmoid(v); }); return;
  }
}

void activation_backward(Activation act, const Matrix& y, Matrix& dy) {
  switch (act) {
    case Activation::kNone: return;
    case Activation::kRelu: {
      // relu'(0) is taken as 0: the output is exactly 0 on the whole closed half-line.
      // A branch-free loop: Eigen's select() compiled to a data-dependent branch here and
      // cost as much as a sixth of a heads training step on random signs.
      double* d = dy.data();
      const double* out = y.data();
      const Eigen::Index n = dy.size();
      for (Eigen::Index i = 0; i < n; ++i) d[i] = out[i] > 0.0 ? d[i] : 0.0;
      return;
    }
    case Activation::kTanh: dy.array() *= 1.0 - y.array().square(); return;
    case Activation::kSigmoid: dy.array() *= y.array() * (1.0 - y.array()); return;
  }
}

}  // namespace curio::nn
