// SPDX-License-Identifier: MIT
// curio/nn/mlp.hpp: stacks of Linear layers with ReLU between them (e.g. 4-4-2, 16-16-1).
#pragma once

#include <string>
#include <vector>

#include <curio/nn/activations.hpp>
#include <curio/nn/linear.hpp>

namespace curio::nn {

/// What one MLP forward pass leaves for its backward pass. Reuse one per call site (or per
/// time step for back-propagation through time): after the first use no call allocates.
struct MlpCache {
  std::vector<Matrix> hidden;  ///< post-ReLU output of each hidden layer (N x width)
  Matrix out;                  ///< network output (N x last width), after the output activation
  std::vector<Matrix> delta;   ///< backward scratch (two ping-pong buffers)
};

/// sizes = {in, h1, ..., out}: Linear layers with ReLU after every layer but the last, whose
/// activation is `output_activation` (none by default: scores or logits).
class Mlp {
 public:
  Mlp() = default;
  /// Layers are named "<name>.<i>", i from 0. sizes needs at least two entries.
  Mlp(const std::string& name, std::vector<int> sizes,
      Activation output_activation = Activation::kNone);

  /// He init for the ReLU layers, Xavier for the output layer.
  void init(Rng& rng);

  int in_features() const { return sizes_.front(); }
  int out_features() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const std::vector<int>& sizes() const { return sizes_; }
  Linear& layer(int i) { return layers_[static_cast<size_t>(i)]; }
  const Linear& layer(int i) const { return layers_[static_cast<size_t>(i)]; }

  /// x: N x in. The output is cache.out (N x out).
  void forward(const ConstRef& x, MlpCache& cache) const;

  /// dy = dL/d(cache.out). Accumulates parameter gradients; writes dL/dx into *dx unless null
  /// (skip it for frozen inputs: it saves the largest product).
  void backward(const ConstRef& x, MlpCache& cache, const ConstRef& dy, Matrix* dx);

  void collect(ParameterSet& set) {
    for (Linear& l : layers_) l.collect(set);
  }

 private:
  std::vector<int> sizes_;
  std::vector<Linear> layers_;
  Activation output_activation_ = Activation::kNone;
};

}  // namespace curio::nn
