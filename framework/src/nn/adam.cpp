// SPDX-License-Identifier: MIT
// Adam optimiser with bias correction and per-step learning rate.
#include <curio/nn/adam.hpp>

#include <algorithm>
#include <cmath>

#include <curio/errors.hpp>

namespace curio::nn {

void Adam::reset() {
  t_ = 0;
  m_.clear();
  v_.clear();
}

void Adam::step(const ParameterSet& params, double learning_rate) {
  if (m_.empty() && t_ == 0) {
    m_.reserve(static_cast<size_t>(params.size()));
    v_.reserve(static_cast<size_t>(params.size()));
    for (const Parameter* p : params) {
      m_.push_back(Matrix::Zero(p->value.rows(), p->value.cols()));
      v_.push_back(Matrix::Zero(p->value.rows(), p->value.cols()));
    }
  }
  if (static_cast<int>(m_.size()) != params.size())
    throw Error("nn::Adam: state is for " + std::to_string(m_.size()) +
                " parameters, the set has " + std::to_string(params.size()));
  ++t_;
  const double b1 = options_.beta1;
  const double b2 = options_.beta2;
  const double bc1 = 1.0 - std::pow(b1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(b2, static_cast<double>(t_));
  // value -= lr/bc1 * m / (sqrt(v/bc2) + eps), rewritten with the corrections folded into two
  // scalars (multiply through by sqrt(bc2)): the same numbers, no per-element divisions by bc.
  const double step_size = learning_rate * std::sqrt(bc2) / bc1;
  const double eps_hat = options_.epsilon * std::sqrt(bc2);
  const double wd = options_.weight_decay;
  for (int i = 0; i < params.size(); ++i) {
    Parameter& p = params[i];
    Matrix& m = m_[static_cast<size_t>(i)];
    Matrix& v = v_[static_cast<size_t>(i)];
    if (m.rows() != p.value.rows() || m.cols() != p.value.cols())
      throw Error("nn::Adam: parameter '" + p.name + "' changed shape since the first step");
    // The three array statements run block by block, so that each block of the four arrays
    // is still in L1 for the next statement (whole-matrix statements stream every array
    // through the cache three times). Per element the operations are the same.
    constexpr Eigen::Index kBlock = 512;
    const Eigen::Index n = p.value.size();
    for (Eigen::Index at = 0; at < n; at += kBlock) {
      const Eigen::Index len = std::min(kBlock, n - at);
      auto value = Eigen::Map<Eigen::ArrayXd>(p.value.data() + at, len);
      const auto grad = Eigen::Map<const Eigen::ArrayXd>(p.grad.data() + at, len);
      auto mm = Eigen::Map<Eigen::ArrayXd>(m.data() + at, len);
      auto vv = Eigen::Map<Eigen::ArrayXd>(v.data() + at, len);
      if (wd != 0.0) {
        const auto g = grad + wd * value;
        mm = b1 * mm + (1.0 - b1) * g;
        vv = b2 * vv + (1.0 - b2) * g.square();
      } else {
        mm = b1 * mm + (1.0 - b1) * grad;
        vv = b2 * vv + (1.0 - b2) * grad.square();
      }
      value -= step_size * mm / (vv.sqrt() + eps_hat);
    }
  }
}

void Adam::set_state(AdamOptions options, int64_t steps, std::vector<Matrix> m,
                     std::vector<Matrix> v) {
  if (m.size() != v.size()) throw Error("nn::Adam: first and second moments differ in count");
  for (size_t i = 0; i < m.size(); ++i)
    if (m[i].rows() != v[i].rows() || m[i].cols() != v[i].cols())
      throw Error("nn::Adam: first and second moments differ in shape");
  options_ = options;
  t_ = steps;
  m_ = std::move(m);
  v_ = std::move(v);
}

}  // namespace curio::nn
