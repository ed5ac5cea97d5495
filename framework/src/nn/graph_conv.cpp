// SPDX-License-Identifier: MIT
// Graph convolution over object nodes with a spatial affinity; grouped blocks share W.
#include <curio/nn/graph_conv.hpp>

#include <cmath>

#include <curio/errors.hpp>

namespace curio::nn {

void spatial_affinity(const ConstRef& centres, Matrix& alpha, bool row_normalize) {
  if (centres.cols() != 2) throw Error("nn::spatial_affinity: centres must be K x 2");
  const Eigen::Index k = centres.rows();
  alpha.resize(k, k);
  double d_max = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    alpha(i, i) = 0.0;
    for (Eigen::Index j = i + 1; j < k; ++j) {
      const double d = (centres.row(i) - centres.row(j)).norm();
      alpha(i, j) = alpha(j, i) = d;
      d_max = std::max(d_max, d);
    }
  }
  // d_max = 0 means every distance is 0: exp(-0/0) is read as exp(0) = 1 (all one place).
  const double scale = d_max > 0.0 ? 1.0 / d_max : 0.0;
  alpha = (-scale * alpha.array()).exp();
  if (row_normalize) {
    for (Eigen::Index i = 0; i < k; ++i) alpha.row(i) /= alpha.row(i).sum();
  }
}

GraphConv::GraphConv(const std::string& name, int in_features, int out_features,
                     Activation activation, int groups)
    : weight_(name + ".weight", out_features, in_features),
      activation_(activation),
      groups_(groups) {
  if (groups < 1) throw Error("nn::GraphConv '" + name + "': groups must be >= 1");
}

void GraphConv::init(Rng& rng) {
  init_weight(weight_.value, activation_ == Activation::kRelu ? Init::kHe : Init::kXavier, rng);
}

void GraphConv::forward(const ConstRef& alpha, const ConstRef& z, GraphConvCache& cache) const {
  const Eigen::Index k = z.rows();
  const int in = in_features();
  const int out = out_features();
  // alpha z first: mixing K nodes is cheap, and the mixed input is what dW needs.
  cache.mixed.resize(k, z.cols());
  cache.mixed.noalias() = alpha * z;
  cache.out.resize(k, static_cast<Eigen::Index>(groups_) * out);
  for (int g = 0; g < groups_; ++g)
    cache.out.middleCols(g * out, out).noalias() =
        cache.mixed.middleCols(g * in, in) * weight_.value.transpose();
  apply_activation(activation_, cache.out);
}

void GraphConv::backward(const ConstRef& alpha, const ConstRef& z, GraphConvCache& cache,
                         const ConstRef& dout, Matrix* dz, Matrix* dalpha) {
  const Eigen::Index k = z.rows();
  const int in = in_features();
  const int out = out_features();
  cache.dpre = dout;
  activation_backward(activation_, cache.out, cache.dpre);
  for (int g = 0; g < groups_; ++g)
    weight_.grad.noalias() +=
        cache.dpre.middleCols(g * out, out).transpose() * cache.mixed.middleCols(g * in, in);
  if (dz == nullptr && dalpha == nullptr) return;
  cache.dmixed.resize(k, z.cols());
  for (int g = 0; g < groups_; ++g)
    cache.dmixed.middleCols(g * in, in).noalias() =
        cache.dpre.middleCols(g * out, out) * weight_.value;
  if (dz != nullptr) {
    dz->resize(k, z.cols());
    dz->noalias() = alpha.transpose() * cache.dmixed;
  }
  if (dalpha != nullptr) {
    dalpha->resize(k, k);
    dalpha->noalias() = cache.dmixed * z.transpose();
  }
}

void blocks_to_rows(const ConstRef& in, int groups, Matrix& out) {
  const Eigen::Index k = in.rows();
  const Eigen::Index d = in.cols() / groups;
  out.resize(k * groups, d);
  for (Eigen::Index r = 0; r < k; ++r)
    for (int g = 0; g < groups; ++g) out.row(r * groups + g) = in.block(r, g * d, 1, d);
}

void rows_to_blocks(const ConstRef& in, int groups, Matrix& out) {
  const Eigen::Index k = in.rows() / groups;
  const Eigen::Index d = in.cols();
  out.resize(k, d * groups);
  for (Eigen::Index r = 0; r < k; ++r)
    for (int g = 0; g < groups; ++g) out.block(r, g * d, 1, d) = in.row(r * groups + g);
}

}  // namespace curio::nn
