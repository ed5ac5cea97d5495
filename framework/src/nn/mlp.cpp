// SPDX-License-Identifier: MIT
// Multi-layer perceptron: Linear + ReLU stacks with a cached forward and written-out backward.
#include <curio/nn/mlp.hpp>

#include <curio/errors.hpp>

namespace curio::nn {

Mlp::Mlp(const std::string& name, std::vector<int> sizes, Activation output_activation)
    : sizes_(std::move(sizes)), output_activation_(output_activation) {
  if (sizes_.size() < 2)
    throw Error("nn::Mlp '" + name + "': needs at least an input and an output size");
  for (size_t i = 0; i + 1 < sizes_.size(); ++i)
    layers_.emplace_back(name + "." + std::to_string(i), sizes_[i], sizes_[i + 1]);
}

void Mlp::init(Rng& rng) {
  for (size_t i = 0; i < layers_.size(); ++i)
    layers_[i].init(rng, i + 1 < layers_.size() ? Init::kHe : Init::kXavier);
}

void Mlp::forward(const ConstRef& x, MlpCache& cache) const {
  const size_t n_hidden = layers_.size() - 1;
  if (cache.hidden.size() != n_hidden) cache.hidden.resize(n_hidden);
  for (size_t i = 0; i < layers_.size(); ++i) {
    const bool last = i + 1 == layers_.size();
    Matrix& y = last ? cache.out : cache.hidden[i];
    if (i == 0) {
      layers_[i].forward(x, y);
    } else {
      layers_[i].forward(cache.hidden[i - 1], y);
    }
    apply_activation(last ? output_activation_ : Activation::kRelu, y);
  }
}

void Mlp::backward(const ConstRef& x, MlpCache& cache, const ConstRef& dy, Matrix* dx) {
  if (cache.delta.size() != 2) cache.delta.resize(2);
  // delta[cur] holds dL/d(pre-activation) of layer i; the ping-pong avoids copies.
  int cur = 0;
  cache.delta[cur] = dy;
  activation_backward(output_activation_, cache.out, cache.delta[cur]);
  for (int i = static_cast<int>(layers_.size()) - 1; i >= 0; --i) {
    Matrix& d = cache.delta[static_cast<size_t>(cur)];
    if (i == 0) {
      layers_[0].backward(x, d, dx);
      break;
    }
    Matrix& d_below = cache.delta[static_cast<size_t>(1 - cur)];
    const Matrix& a_below = cache.hidden[static_cast<size_t>(i - 1)];
    layers_[static_cast<size_t>(i)].backward(a_below, d, &d_below);
    activation_backward(Activation::kRelu, a_below, d_below);
    cur = 1 - cur;
  }
}

}  // namespace curio::nn
