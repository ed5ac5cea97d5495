// SPDX-License-Identifier: MIT
// Fully connected layer: forward, written-out backward, initialisation.
#include <curio/nn/linear.hpp>

#include <cmath>

namespace curio::nn {

void init_weight(Matrix& w, Init init, Rng& rng) {
  const double fan_out = static_cast<double>(w.rows());
  const double fan_in = static_cast<double>(w.cols());
  const double std_dev =
      init == Init::kHe ? std::sqrt(2.0 / fan_in) : std::sqrt(2.0 / (fan_in + fan_out));
  // Column by column, row by row: a fixed order so that a seed gives the same weights.
  for (Eigen::Index j = 0; j < w.cols(); ++j)
    for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, j) = std_dev * rng.normal();
}

Linear::Linear(const std::string& name, int in_features, int out_features)
    : weight_(name + ".weight", out_features, in_features),
      bias_(name + ".bias", 1, out_features) {}

void Linear::init(Rng& rng, Init init) {
  init_weight(weight_.value, init, rng);
  bias_.value.setZero();
}

void Linear::forward(const ConstRef& x, Matrix& y) const {
  y.resize(x.rows(), weight_.value.rows());
  y.noalias() = x * weight_.value.transpose();
  y.rowwise() += bias_.value.row(0);
}

void Linear::backward(const ConstRef& x, const ConstRef& dy, Matrix* dx) {
  weight_.grad.noalias() += dy.transpose() * x;
  bias_.grad.row(0) += dy.colwise().sum();
  if (dx != nullptr) {
    dx->resize(dy.rows(), weight_.value.cols());
    dx->noalias() = dy * weight_.value;
  }
}

}  // namespace curio::nn
