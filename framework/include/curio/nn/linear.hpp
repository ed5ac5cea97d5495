// SPDX-License-Identifier: MIT
// curio/nn/linear.hpp: fully connected layer y = W x + b, batched over rows.
#pragma once

#include <string>

#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

namespace curio::nn {

/// Weight initialisation: He (normal, variance 2/fan_in) before a ReLU, Xavier/Glorot (normal,
/// variance 2/(fan_in+fan_out)) elsewhere. Biases start at zero.
enum class Init { kHe, kXavier };

/// Fills `w` (fan_out x fan_in) with the chosen scheme from `rng`.
void init_weight(Matrix& w, Init init, Rng& rng);

/// y = x W^T + b for every row of x. x: N x in, y: N x out; W: out x in, b: 1 x out.
/// Stateless between calls: backward() takes the same x that forward() saw (the caller keeps
/// it), so one Linear can be applied at many time steps and back-propagated through all.
class Linear {
 public:
  Linear() = default;
  /// Parameters are named "<name>.weight" and "<name>.bias"; values start at zero: call init().
  Linear(const std::string& name, int in_features, int out_features);

  void init(Rng& rng, Init init = Init::kHe);

  int in_features() const { return static_cast<int>(weight_.value.cols()); }
  int out_features() const { return static_cast<int>(weight_.value.rows()); }

  /// y = x W^T + b. `y` is resized only when its shape differs (no allocation when reused);
  /// it must not be `x` itself.
  void forward(const ConstRef& x, Matrix& y) const;

  /// Adds dL/dW and dL/db to the gradients, and writes dL/dx (N x in) into *dx unless null.
  /// `dy` is dL/dy (N x out); `x` the input of the matching forward().
  void backward(const ConstRef& x, const ConstRef& dy, Matrix* dx);

  void collect(ParameterSet& set) {
    set.add(weight_);
    set.add(bias_);
  }
  Parameter& weight() { return weight_; }
  Parameter& bias() { return bias_; }
  const Parameter& weight() const { return weight_; }
  const Parameter& bias() const { return bias_; }

 private:
  Parameter weight_;
  Parameter bias_;
};

}  // namespace curio::nn
