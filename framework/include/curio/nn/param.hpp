// SPDX-License-Identifier: MIT
// curio/nn/param.hpp: named trainable tensors (value + gradient) and ordered sets of them.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <curio/eigen.hpp>

#include <curio/errors.hpp>  // curio::Error, which every nn function throws

namespace curio::nn {

/// Every tensor in curio::nn is a dense double matrix; a batch is a set of ROWS (N x features).
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using RowVector = Eigen::RowVectorXd;
/// Read-only view of a matrix or a contiguous-column block of one (no copy, no allocation).
using ConstRef = Eigen::Ref<const Matrix>;
/// Read-only view of a column vector or a column of a matrix.
using ConstVectorRef = Eigen::Ref<const Vector>;

/// One trainable tensor: its value and the gradient that backward passes ADD to.
/// Layers own their Parameters; call zero_grad() before each accumulation of a loss.
struct Parameter {
  std::string name;  ///< dotted path, e.g. "lstm.weight"; checkpoints match by it
  Matrix value;
  Matrix grad;  ///< same shape as value

  Parameter() = default;
  Parameter(std::string parameter_name, int rows, int cols)
      : name(std::move(parameter_name)),
        value(Matrix::Zero(rows, cols)),
        grad(Matrix::Zero(rows, cols)) {}

  void zero_grad() { grad.setZero(); }
  Eigen::Index size() const { return value.size(); }
};

/// A non-owning, ordered list of parameters. The order is the one Adam state and checkpoints
/// use. Collect it afresh (layer.collect(set)) after the owning object was moved or copied:
/// it holds raw pointers.
class ParameterSet {
 public:
  ParameterSet() = default;

  void add(Parameter& p) { params_.push_back(&p); }
  void add(const ParameterSet& other) {
    params_.insert(params_.end(), other.params_.begin(), other.params_.end());
  }

  int size() const { return static_cast<int>(params_.size()); }
  bool empty() const { return params_.empty(); }
  Parameter& operator[](int i) const { return *params_[static_cast<size_t>(i)]; }

  /// Total number of scalars over all parameters.
  Eigen::Index num_scalars() const {
    Eigen::Index n = 0;
    for (const Parameter* p : params_) n += p->size();
    return n;
  }
  void zero_grad() const {
    for (Parameter* p : params_) p->zero_grad();
  }
  /// The parameter of that name, or nullptr.
  Parameter* find(const std::string& name) const {
    for (Parameter* p : params_)
      if (p->name == name) return p;
    return nullptr;
  }

  auto begin() const { return params_.begin(); }
  auto end() const { return params_.end(); }

 private:
  std::vector<Parameter*> params_;
};

/// Euclidean norm of all gradients of `set` taken together.
inline double grad_norm(const ParameterSet& set) {
  double sq = 0.0;
  for (const Parameter* p : set) sq += p->grad.squaredNorm();
  return std::sqrt(sq);
}

/// Scales all gradients of `set` so that their joint norm is at most `max_norm` (the usual
/// safeguard of actor-critic training); returns the norm before clipping.
inline double clip_grad_norm(const ParameterSet& set, double max_norm) {
  const double norm = grad_norm(set);
  if (norm > max_norm && norm > 0.0) {
    const double scale = max_norm / norm;
    for (Parameter* p : set) p->grad *= scale;
  }
  return norm;
}

}  // namespace curio::nn
