// SPDX-License-Identifier: MIT
// EXPECT_MATRIX_NEAR / ASSERT_MATRIX_NEAR: element-wise Eigen comparison naming the first miss.
#pragma once

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <curio/eigen.hpp>

namespace curio::testing {

/// Passes when a and b have the same shape and |a(i,j) - b(i,j)| <= tol everywhere (NaN never
/// passes). The failure names the shapes, or the first differing (row, col) in column-major
/// order with both values and the difference.
inline ::testing::AssertionResult matrix_near(const char* a_expr, const char* b_expr,
                                              const char* tol_expr, const Eigen::MatrixXd& a,
                                              const Eigen::MatrixXd& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << a_expr << " is " << a.rows() << " x " << a.cols() << " but " << b_expr << " is "
           << b.rows() << " x " << b.cols();
  }
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double d = std::abs(a(i, j) - b(i, j));
      if (!(d <= tol)) {
        std::ostringstream out;
        out.precision(17);
        out << a_expr << " and " << b_expr << " differ at (" << i << ", " << j << "): " << a(i, j)
            << " vs " << b(i, j) << ", difference " << d << " > " << tol_expr << " = " << tol;
        return ::testing::AssertionFailure() << out.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace curio::testing

#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::curio::testing::matrix_near, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::curio::testing::matrix_near, a, b, tol)
