// SPDX-License-Identifier: MIT
// Softmax, log-softmax, categorical entropy and cross-entropy, with their gradients.
#include <curio/nn/softmax.hpp>

#include <cmath>

#include <curio/errors.hpp>

namespace curio::nn {
namespace {

// p log p with the limit 0 at p = 0 (a one-hot belief has entropy exactly 0).
inline double p_log_p(double p) { return p > 0.0 ? p * std::log(p) : 0.0; }
inline double safe_log(double p) { return p > 0.0 ? std::log(p) : 0.0; }

}  // namespace

void softmax_rows(const ConstRef& z, Matrix& p) {
  p.resize(z.rows(), z.cols());
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    const double m = z.row(r).maxCoeff();
    p.row(r) = (z.row(r).array() - m).exp();
    p.row(r) /= p.row(r).sum();
  }
}

void log_softmax_rows(const ConstRef& z, Matrix& lp) {
  lp.resize(z.rows(), z.cols());
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    const double m = z.row(r).maxCoeff();
    const double lse = m + std::log((z.row(r).array() - m).exp().sum());
    lp.row(r) = z.row(r).array() - lse;
  }
}

void softmax_backward_rows(const ConstRef& p, const ConstRef& dp, Matrix& dz) {
  dz.resize(p.rows(), p.cols());
  for (Eigen::Index r = 0; r < p.rows(); ++r) {
    const double inner = p.row(r).dot(dp.row(r));
    dz.row(r) = p.row(r).array() * (dp.row(r).array() - inner);
  }
}

void log_softmax_backward_rows(const ConstRef& p, const ConstRef& dlp, Matrix& dz) {
  dz.resize(p.rows(), p.cols());
  for (Eigen::Index r = 0; r < p.rows(); ++r) dz.row(r) = dlp.row(r) - dlp.row(r).sum() * p.row(r);
}

void entropy_rows(const ConstRef& p, Vector& h) {
  h.resize(p.rows());
  for (Eigen::Index r = 0; r < p.rows(); ++r) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < p.cols(); ++j) s -= p_log_p(p(r, j));
    h(r) = s;
  }
}

void entropy_backward_rows(const ConstRef& p, const ConstVectorRef& dh, Matrix& dz) {
  dz.resize(p.rows(), p.cols());
  for (Eigen::Index r = 0; r < p.rows(); ++r) {
    double h = 0.0;
    for (Eigen::Index j = 0; j < p.cols(); ++j) h -= p_log_p(p(r, j));
    // dH/dz_j = -p_j (log p_j + H); a zero-probability entry has zero gradient.
    for (Eigen::Index j = 0; j < p.cols(); ++j)
      dz(r, j) = -dh(r) * p(r, j) * (safe_log(p(r, j)) + h);
  }
}

double cross_entropy_rows(const ConstRef& z, const std::vector<int>& labels, Matrix& p,
                          Matrix* dz) {
  if (static_cast<Eigen::Index>(labels.size()) != z.rows())
    throw Error("nn::cross_entropy_rows: " + std::to_string(labels.size()) + " labels for " +
                std::to_string(z.rows()) + " rows");
  softmax_rows(z, p);
  int count = 0;
  for (int y : labels) count += y >= 0 ? 1 : 0;
  if (dz != nullptr) dz->setZero(z.rows(), z.cols());
  if (count == 0) return 0.0;
  const double inv = 1.0 / count;
  double loss = 0.0;
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    const int y = labels[static_cast<size_t>(r)];
    if (y < 0) continue;
    if (y >= z.cols())
      throw Error("nn::cross_entropy_rows: label " + std::to_string(y) + " of row " +
                  std::to_string(r) + " is out of range for " + std::to_string(z.cols()) +
                  " classes");
    // -log p_y from the logits directly (log-sum-exp), exact even when p_y underflows.
    const double m = z.row(r).maxCoeff();
    const double lse = m + std::log((z.row(r).array() - m).exp().sum());
    loss += lse - z(r, y);
    if (dz != nullptr) {
      dz->row(r) = inv * p.row(r);
      (*dz)(r, y) -= inv;
    }
  }
  return loss * inv;
}

void softmax(const ConstVectorRef& z, Vector& p) {
  const double m = z.maxCoeff();
  p = (z.array() - m).exp();
  p /= p.sum();
}

void log_softmax(const ConstVectorRef& z, Vector& lp) {
  const double m = z.maxCoeff();
  const double lse = m + std::log((z.array() - m).exp().sum());
  lp = z.array() - lse;
}

void softmax_backward(const ConstVectorRef& p, const ConstVectorRef& dp, Vector& dz) {
  const double inner = p.dot(dp);
  dz = p.array() * (dp.array() - inner);
}

void log_softmax_backward(const ConstVectorRef& p, const ConstVectorRef& dlp, Vector& dz) {
  dz = dlp - dlp.sum() * p;
}

double entropy(const ConstVectorRef& p) {
  double h = 0.0;
  for (Eigen::Index j = 0; j < p.size(); ++j) h -= p_log_p(p(j));
  return h;
}

void entropy_backward(const ConstVectorRef& p, Vector& dz) {
  const double h = entropy(p);
  dz.resize(p.size());
  for (Eigen::Index j = 0; j < p.size(); ++j) dz(j) = -p(j) * (safe_log(p(j)) + h);
}

}  // namespace curio::nn
