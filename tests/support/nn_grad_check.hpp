// SPDX-License-Identifier: MIT
// Central-difference gradient checks for the curio::nn tests.
#pragma once

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <curio/eigen.hpp>

#include <curio/rng.hpp>

namespace curio::testing {

/// A matrix of standard normal entries from `rng` (deterministic test data).
inline Eigen::MatrixXd random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols,
                                     double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

/// Compares `analytic` with the central difference (L(x + h e_i) - L(x - h e_i)) / 2h for every
/// entry i of `x`, where `loss` re-evaluates L with x's current contents (x is perturbed in
/// place and restored). The relative error is max_i |a_i - n_i| / max(max_i |a_i|, max_i |n_i|)
/// (the max-norm relative error); it must be below `tol`. A gradient that is zero everywhere
/// in both fails (it would check nothing) unless allow_zero.
inline ::testing::AssertionResult gradient_matches(const std::string& what, Eigen::MatrixXd& x,
                                                   const Eigen::MatrixXd& analytic,
                                                   const std::function<double()>& loss,
                                                   double tol = 1e-6, double h = 1e-5,
                                                   bool allow_zero = false) {
  if (analytic.rows() != x.rows() || analytic.cols() != x.cols()) {
    return ::testing::AssertionFailure()
           << what << ": analytic gradient is " << analytic.rows() << " x " << analytic.cols()
           << ", the variable " << x.rows() << " x " << x.cols();
  }
  Eigen::MatrixXd numeric(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double saved = x.data()[i];
    x.data()[i] = saved + h;
    const double plus = loss();
    x.data()[i] = saved - h;
    const double minus = loss();
    x.data()[i] = saved;
    numeric.data()[i] = (plus - minus) / (2.0 * h);
  }
  const double scale = std::max(analytic.cwiseAbs().maxCoeff(), numeric.cwiseAbs().maxCoeff());
  if (!(scale > 0.0)) {
    if (allow_zero) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << what << ": gradient is zero everywhere";
  }
  Eigen::Index worst = 0;
  double worst_err = -1.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double err = std::abs(analytic.data()[i] - numeric.data()[i]);
    if (!(err <= worst_err)) {
      worst_err = err;
      worst = i;
    }
  }
  const double rel = worst_err / scale;
  if (!(rel < tol)) {
    std::ostringstream out;
    out.precision(12);
    out << what << ": relative error " << rel << " >= " << tol << " at (" << worst % x.rows()
        << ", " << worst / x.rows() << "): analytic " << analytic.data()[worst] << ", numeric "
        << numeric.data()[worst];
    return ::testing::AssertionFailure() << out.str();
  }
  return ::testing::AssertionSuccess() << what << ": relative error " << rel;
}

}  // namespace curio::testing
