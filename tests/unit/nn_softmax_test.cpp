// SPDX-License-Identifier: MIT
// Unit under test: curio::nn softmax / log-softmax / entropy / cross-entropy and their
// gradients, and a small composite policy-style loss (LSTM -> GCN -> MLP -> softmax) checked
// end to end by finite differences.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <curio/nn/graph_conv.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/softmax.hpp>

#include "support/matrix_near.hpp"
#include "support/nn_grad_check.hpp"

namespace curio::nn {
namespace {

using curio::testing::gradient_matches;
using curio::testing::random_matrix;

TEST(NnSoftmaxTest, RowsAreDistributionsAndStableForHugeLogits) {
  Matrix z(3, 4);
  z << 1, 2, 3, 4, 1000, 1000, -1000, 0, -5e300, 0, 0, 0;
  Matrix p, lp;
  softmax_rows(z, p);
  log_softmax_rows(z, lp);
  ASSERT_TRUE(p.allFinite());
  ASSERT_TRUE(lp.allFinite());
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(p.row(r).sum(), 1.0, 1e-15);
  EXPECT_NEAR(p(1, 0), 0.5, 1e-15);
  EXPECT_NEAR(p(0, 3),
              std::exp(4.0) / (std::exp(1.0) + std::exp(2.0) + std::exp(3.0) + std::exp(4.0)),
              1e-15);
  // log-softmax stays exact where softmax underflows to 0.
  EXPECT_EQ(p(1, 2), 0.0);
  EXPECT_NEAR(lp(1, 2), -2000.0 - std::log(2.0), 1e-9);
  EXPECT_NEAR(lp(0, 1), std::log(p(0, 1)), 1e-14);
}

TEST(NnSoftmaxTest, EntropyOfKnownDistributions) {
  Vector uniform = Vector::Constant(4, 0.25);
  EXPECT_NEAR(entropy(uniform), std::log(4.0), 1e-15);
  Vector one_hot = Vector::Zero(3);
  one_hot(1) = 1.0;
  EXPECT_EQ(entropy(one_hot), 0.0);
  Matrix rows(2, 2);
  rows << 0.5, 0.5, 1.0, 0.0;
  Vector h;
  entropy_rows(rows, h);
  EXPECT_NEAR(h(0), std::log(2.0), 1e-15);
  EXPECT_EQ(h(1), 0.0);
}

TEST(NnSoftmaxTest, SoftmaxBackwardMatchesFiniteDifferences) {
  Rng rng(1);
  Matrix z = random_matrix(rng, 3, 5);
  const Matrix r = random_matrix(rng, 3, 5);
  Matrix p, dz;
  auto loss = [&] {
    Matrix q;
    softmax_rows(z, q);
    return (r.array() * q.array()).sum();
  };
  softmax_rows(z, p);
  softmax_backward_rows(p, r, dz);
  EXPECT_TRUE(gradient_matches("softmax", z, dz, loss));
}

TEST(NnSoftmaxTest, LogSoftmaxBackwardMatchesFiniteDifferences) {
  Rng rng(2);
  Matrix z = random_matrix(rng, 4, 3, 3.0);
  const Matrix r = random_matrix(rng, 4, 3);
  Matrix p, dz;
  auto loss = [&] {
    Matrix lp;
    log_softmax_rows(z, lp);
    return (r.array() * lp.array()).sum();
  };
  softmax_rows(z, p);
  log_softmax_backward_rows(p, r, dz);
  EXPECT_TRUE(gradient_matches("log_softmax", z, dz, loss));
}

TEST(NnSoftmaxTest, EntropyBackwardMatchesFiniteDifferences) {
  Rng rng(3);
  Matrix z = random_matrix(rng, 3, 6, 2.0);
  const Vector w = random_matrix(rng, 3, 1);
  Matrix p, dz;
  auto loss = [&] {
    Matrix q;
    Vector h;
    softmax_rows(z, q);
    entropy_rows(q, h);
    return w.dot(h);
  };
  softmax_rows(z, p);
  entropy_backward_rows(p, w, dz);
  EXPECT_TRUE(gradient_matches("entropy", z, dz, loss));
}

TEST(NnSoftmaxTest, VectorVersionsMatchRowVersionsAndFiniteDifferences) {
  Rng rng(4);
  Matrix z = random_matrix(rng, 7, 1);
  Vector p, lp, dz_soft, dz_log, dz_ent;
  softmax(z.col(0), p);
  log_softmax(z.col(0), lp);
  Matrix p_rows;
  softmax_rows(z.transpose(), p_rows);
  EXPECT_MATRIX_NEAR(Matrix(p.transpose()), p_rows, 1e-16);
  EXPECT_MATRIX_NEAR(Matrix(lp), Matrix(p.array().log()), 1e-14);
  const Vector r = random_matrix(rng, 7, 1);
  softmax_backward(p, r, dz_soft);
  log_softmax_backward(p, r, dz_log);
  entropy_backward(p, dz_ent);
  EXPECT_TRUE(gradient_matches("softmax", z, dz_soft, [&] {
    Vector q;
    softmax(z.col(0), q);
    return r.dot(q);
  }));
  EXPECT_TRUE(gradient_matches("log_softmax", z, dz_log, [&] {
    Vector q;
    log_softmax(z.col(0), q);
    return r.dot(q);
  }));
  EXPECT_TRUE(gradient_matches("entropy", z, dz_ent, [&] {
    Vector q;
    softmax(z.col(0), q);
    return entropy(q);
  }));
}

TEST(NnSoftmaxTest, CrossEntropyIgnoresUnlabelledRowsAndMatchesFiniteDifferences) {
  Rng rng(5);
  Matrix z = random_matrix(rng, 5, 3);
  const std::vector<int> labels = {2, -1, 0, -1, 1};
  Matrix p, dz;
  const double loss0 = cross_entropy_rows(z, labels, p, &dz);
  // Mean over the three labelled rows of -log p_y.
  Matrix lp;
  log_softmax_rows(z, lp);
  EXPECT_NEAR(loss0, -(lp(0, 2) + lp(2, 0) + lp(4, 1)) / 3.0, 1e-14);
  EXPECT_EQ(dz.row(1), Matrix::Zero(1, 3));
  EXPECT_EQ(dz.row(3), Matrix::Zero(1, 3));
  EXPECT_TRUE(gradient_matches("cross_entropy", z, dz, [&] {
    Matrix q;
    return cross_entropy_rows(z, labels, q, nullptr);
  }));
  EXPECT_EQ(cross_entropy_rows(z, {-1, -1, -1, -1, -1}, p, &dz), 0.0);
  EXPECT_EQ(dz, Matrix::Zero(5, 3));
  EXPECT_THROW(cross_entropy_rows(z, {3, 0, 0, 0, 0}, p, nullptr), curio::Error);
  EXPECT_THROW(cross_entropy_rows(z, {0, 0}, p, nullptr), curio::Error);
}

// A miniature of the learned policy's actor-critic loss, to check that the layers compose:
// T steps of x_t (K x 16) -> LSTM(16 -> 8) -> K x (2 concepts x 4) -> GCN(4->4, relu) ->
// GCN(4->3, tanh) -> (2K) x 3 slot rows -> MLP 3-5-1 -> 2K logits -> log-softmax;
// value = MLP 3-4-1 of the mean slot row. Per step:
//   L_t = -A_t log p(a_t) - beta H(p) + (v - R_t)^2.
class CompositeLossTest : public ::testing::Test {
 protected:
  static constexpr int kSteps = 4, kK = 3, kGroups = 2;

  CompositeLossTest()
      : lstm_("lstm", 16, 8),
        gcn1_("gcn1", 4, 4, Activation::kRelu, kGroups),
        gcn2_("gcn2", 4, 3, Activation::kTanh, kGroups),
        head_("head", {3, 5, 1}),
        value_("value", {3, 4, 1}) {
    Rng rng(6);
    lstm_.init(rng);
    gcn1_.init(rng);
    gcn2_.init(rng);
    head_.init(rng);
    value_.init(rng);
    lstm_.collect(params_);
    gcn1_.collect(params_);
    gcn2_.collect(params_);
    head_.collect(params_);
    value_.collect(params_);
    for (Parameter* p : params_)
      if (p->name.find("bias") != std::string::npos)
        p->value = random_matrix(rng, 1, p->value.cols(), 0.2);
    spatial_affinity(random_matrix(rng, kK, 2), alpha_);
    for (int t = 0; t < kSteps; ++t) {
      xs_.push_back(random_matrix(rng, kK, 16));
      actions_.push_back(rng.below(kK * kGroups));
      advantages_.push_back(rng.normal());
      returns_.push_back(rng.normal());
    }
  }

  struct StepCache {
    GraphConvCache g1, g2;
    Matrix rows, pooled;
    MlpCache head, value;
    Vector p;
  };

  // Forward over all steps; fills caches_ and returns the loss.
  double forward() {
    caches_.assign(kSteps, StepCache());
    trace_.begin(kK, 8);
    double loss = 0.0;
    for (int t = 0; t < kSteps; ++t) {
      StepCache& c = caches_[static_cast<size_t>(t)];
      const Matrix& h = lstm_.step(xs_[static_cast<size_t>(t)], trace_);
      gcn1_.forward(alpha_, h, c.g1);
      gcn2_.forward(alpha_, c.g1.out, c.g2);
      blocks_to_rows(c.g2.out, kGroups, c.rows);
      head_.forward(c.rows, c.head);
      Vector lp;
      log_softmax(c.head.out.col(0), lp);
      softmax(c.head.out.col(0), c.p);
      c.pooled = c.rows.colwise().mean();
      value_.forward(c.pooled, c.value);
      const double v = c.value.out(0, 0);
      loss += -advantages_[static_cast<size_t>(t)] * lp(actions_[static_cast<size_t>(t)]) -
              kBeta * entropy(c.p) +
              (v - returns_[static_cast<size_t>(t)]) * (v - returns_[static_cast<size_t>(t)]);
    }
    return loss;
  }

  void backward() {
    params_.zero_grad();
    std::vector<Matrix> dh(kSteps);
    for (int t = kSteps - 1; t >= 0; --t) {
      StepCache& c = caches_[static_cast<size_t>(t)];
      Vector dlp = Vector::Zero(kK * kGroups), dz_pol, dz_ent;
      dlp(actions_[static_cast<size_t>(t)]) = -advantages_[static_cast<size_t>(t)];
      log_softmax_backward(c.p, dlp, dz_pol);
      entropy_backward(c.p, dz_ent);
      Matrix dscores = dz_pol - kBeta * dz_ent;
      Matrix drows, dpooled, dblocks, dg1;
      head_.backward(c.rows, c.head, dscores, &drows);
      Matrix dv(1, 1);
      dv(0, 0) = 2.0 * (c.value.out(0, 0) - returns_[static_cast<size_t>(t)]);
      value_.backward(c.pooled, c.value, dv, &dpooled);
      drows.rowwise() += dpooled.row(0) / static_cast<double>(drows.rows());
      rows_to_blocks(drows, kGroups, dblocks);
      gcn2_.backward(alpha_, caches_[static_cast<size_t>(t)].g1.out, c.g2, dblocks, &dg1);
      gcn1_.backward(alpha_, trace_.step(t).h, c.g1, dg1, &dh[static_cast<size_t>(t)]);
    }
    lstm_.backward_through_time(trace_, dh, &dxs_);
  }

  static constexpr double kBeta = 0.05;
  LstmCell lstm_;
  GraphConv gcn1_, gcn2_;
  Mlp head_, value_;
  ParameterSet params_;
  Matrix alpha_;
  std::vector<Matrix> xs_, dxs_;
  std::vector<int> actions_;
  std::vector<double> advantages_, returns_;
  LstmTrace trace_;
  std::vector<StepCache> caches_;
};

TEST_F(CompositeLossTest, EveryParameterAndInputMatchesFiniteDifferences) {
  forward();
  backward();
  auto loss = [&] { return forward(); };
  for (Parameter* p : params_) {
    const Matrix g = p->grad;
    if (p->name == "head.1.bias") {
      // Shifting every logit alike leaves the softmax unchanged: the true gradient is 0.
      EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-12);
      continue;
    }
    EXPECT_TRUE(gradient_matches(p->name, p->value, g, loss));
  }
  for (int t = 0; t < kSteps; ++t) {
    const Matrix g = dxs_[static_cast<size_t>(t)];
    EXPECT_TRUE(gradient_matches("x_" + std::to_string(t), xs_[static_cast<size_t>(t)], g, loss));
  }
}

}  // namespace
}  // namespace curio::nn
