// SPDX-License-Identifier: MIT
// Unit under test: curio::nn layers (Linear, Mlp, LstmCell + BPTT, GraphConv, affinity):
// forward semantics and finite-difference checks of every backward pass.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <curio/nn/graph_conv.hpp>
#include <curio/nn/linear.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>

#include "support/matrix_near.hpp"
#include "support/nn_grad_check.hpp"

namespace curio::nn {
namespace {

using curio::testing::gradient_matches;
using curio::testing::random_matrix;

// Loss used throughout: L = sum(R .* y) for a fixed random R, so dL/dy = R exercises every
// output entry with a different weight.
double weighted_sum(const Matrix& r, const Matrix& y) { return (r.array() * y.array()).sum(); }

TEST(NnGradCheckTest, HelperRejectsAWrongGradient) {
  // The checker itself must be able to fail: a gradient off by 1e-4 relative is caught.
  Matrix x(1, 2);
  x << 0.3, -0.7;
  auto loss = [&] { return x(0, 0) * x(0, 0) + 3.0 * x(0, 1); };
  Matrix right(1, 2), wrong(1, 2);
  right << 0.6, 3.0;
  wrong << 0.6, 3.0003;
  EXPECT_TRUE(gradient_matches("right", x, right, loss));
  EXPECT_FALSE(gradient_matches("wrong", x, wrong, loss));
  EXPECT_FALSE(gradient_matches("zero", x, Matrix::Zero(1, 2), [] { return 1.0; }));
}

TEST(NnLinearTest, ForwardIsAffineMapOfEachRow) {
  Linear layer("fc", 3, 2);
  layer.weight().value << 1, 2, 3, -1, 0, 4;
  layer.bias().value << 0.5, -2;
  Matrix x(2, 3);
  x << 1, 0, 0, 1, 1, 1;
  Matrix y;
  layer.forward(x, y);
  Matrix expected(2, 2);
  expected << 1.5, -3, 6.5, 1;
  EXPECT_MATRIX_NEAR(y, expected, 1e-15);
}

TEST(NnLinearTest, GradientsMatchFiniteDifferences) {
  Rng rng(1);
  Linear layer("fc", 5, 3);
  layer.init(rng);
  layer.bias().value = random_matrix(rng, 1, 3);
  Matrix x = random_matrix(rng, 4, 5);
  const Matrix r = random_matrix(rng, 4, 3);
  Matrix y, dx;
  auto loss = [&] {
    Matrix out;
    layer.forward(x, out);
    return weighted_sum(r, out);
  };
  layer.forward(x, y);
  layer.weight().zero_grad();
  layer.bias().zero_grad();
  layer.backward(x, r, &dx);
  const Matrix dw = layer.weight().grad, db = layer.bias().grad;
  EXPECT_TRUE(gradient_matches("dW", layer.weight().value, dw, loss));
  EXPECT_TRUE(gradient_matches("db", layer.bias().value, db, loss));
  EXPECT_TRUE(gradient_matches("dx", x, dx, loss));
}

TEST(NnLinearTest, BackwardAccumulatesIntoGradients) {
  Rng rng(2);
  Linear layer("fc", 2, 2);
  layer.init(rng);
  const Matrix x = random_matrix(rng, 3, 2), dy = random_matrix(rng, 3, 2);
  layer.backward(x, dy, nullptr);
  const Matrix once = layer.weight().grad;
  layer.backward(x, dy, nullptr);
  EXPECT_MATRIX_NEAR(layer.weight().grad, Matrix(2.0 * once), 1e-14);
}

// Every parameter and the input of an MLP against finite differences.
void check_mlp(const std::vector<int>& sizes, Activation out_act, uint64_t seed) {
  Rng rng(seed);
  Mlp mlp("mlp", sizes, out_act);
  mlp.init(rng);
  ParameterSet params;
  mlp.collect(params);
  for (Parameter* p : params)
    if (p->name.find("bias") != std::string::npos)
      p->value = random_matrix(rng, 1, p->value.cols(), 0.1);
  Matrix x = random_matrix(rng, 6, sizes.front());
  const Matrix r = random_matrix(rng, 6, sizes.back());
  auto loss = [&] {
    MlpCache c;
    mlp.forward(x, c);
    return weighted_sum(r, c.out);
  };
  MlpCache cache;
  mlp.forward(x, cache);
  params.zero_grad();
  Matrix dx;
  mlp.backward(x, cache, r, &dx);
  for (Parameter* p : params) {
    const Matrix g = p->grad;
    EXPECT_TRUE(gradient_matches(p->name, p->value, g, loss));
  }
  EXPECT_TRUE(gradient_matches("dx", x, dx, loss));
}

TEST(NnMlpTest, GradientsMatchFiniteDifferences_4_4_2) {
  check_mlp({4, 4, 2}, Activation::kNone, 3);
}
TEST(NnMlpTest, GradientsMatchFiniteDifferences_16_16_1) {
  check_mlp({16, 16, 1}, Activation::kNone, 4);
}
TEST(NnMlpTest, GradientsMatchFiniteDifferences_64_32_1) {
  check_mlp({64, 32, 1}, Activation::kNone, 5);
}
TEST(NnMlpTest, GradientsMatchFiniteDifferences_DeepWithTanhOutput) {
  check_mlp({5, 7, 6, 3}, Activation::kTanh, 6);
}
TEST(NnMlpTest, GradientsMatchFiniteDifferences_SigmoidOutput) {
  check_mlp({3, 4, 2}, Activation::kSigmoid, 7);
}

TEST(NnMlpTest, HiddenLayersAreRectified) {
  Mlp mlp("m", {1, 2, 1});
  mlp.layer(0).weight().value << 1, -1;
  mlp.layer(1).weight().value << 1, 1;
  Matrix x(2, 1);
  x << 3, -2;
  MlpCache c;
  mlp.forward(x, c);
  // relu(3) + relu(-3) = 3; relu(-2) + relu(2) = 2.
  EXPECT_DOUBLE_EQ(c.out(0, 0), 3.0);
  EXPECT_DOUBLE_EQ(c.out(1, 0), 2.0);
}

TEST(NnMlpTest, RejectsTooFewSizes) { EXPECT_THROW(Mlp("m", {4}), curio::Error); }

TEST(NnLstmTest, ForwardMatchesTheGateEquations) {
  Rng rng(8);
  LstmCell cell("lstm", 2, 3);
  cell.init(rng);
  const Matrix x = random_matrix(rng, 2, 2), h = random_matrix(rng, 2, 3),
               c = random_matrix(rng, 2, 3);
  LstmStep s;
  cell.forward(x, h, c, s);
  const Matrix& w = cell.weight().value;
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd xh(5);
    xh << x.row(k).transpose(), h.row(k).transpose();
    const Eigen::VectorXd a = w * xh + cell.bias().value.row(0).transpose();
    for (int j = 0; j < 3; ++j) {
      const double i_g = 1 / (1 + std::exp(-a(j))), f_g = 1 / (1 + std::exp(-a(3 + j)));
      const double g_g = std::tanh(a(6 + j)), o_g = 1 / (1 + std::exp(-a(9 + j)));
      const double c_new = f_g * c(k, j) + i_g * g_g;
      EXPECT_NEAR(s.c(k, j), c_new, 1e-14);
      EXPECT_NEAR(s.h(k, j), o_g * std::tanh(c_new), 1e-14);
    }
  }
}

TEST(NnLstmTest, InitSetsTheForgetBias) {
  Rng rng(9);
  LstmCell cell("lstm", 2, 4);
  cell.init(rng, 1.0);
  EXPECT_EQ(cell.bias().value.middleCols(4, 4), Matrix::Ones(1, 4));
  EXPECT_EQ(cell.bias().value.leftCols(4), Matrix::Zero(1, 4));
}

TEST(NnLstmTest, SingleStepGradientsMatchFiniteDifferences) {
  Rng rng(10);
  LstmCell cell("lstm", 3, 4);
  cell.init(rng);
  cell.bias().value = random_matrix(rng, 1, 16, 0.5);
  Matrix x = random_matrix(rng, 5, 3), h = random_matrix(rng, 5, 4), c = random_matrix(rng, 5, 4);
  const Matrix rh = random_matrix(rng, 5, 4), rc = random_matrix(rng, 5, 4);
  auto loss = [&] {
    LstmStep s;
    cell.forward(x, h, c, s);
    return weighted_sum(rh, s.h) + weighted_sum(rc, s.c);
  };
  LstmStep s;
  cell.forward(x, h, c, s);
  cell.weight().zero_grad();
  cell.bias().zero_grad();
  LstmBackwardScratch scratch;
  Matrix dx, dh, dc;
  cell.backward(s, rh, rc, &dx, &dh, &dc, scratch);
  const Matrix dw = cell.weight().grad, db = cell.bias().grad;
  EXPECT_TRUE(gradient_matches("dW", cell.weight().value, dw, loss));
  EXPECT_TRUE(gradient_matches("db", cell.bias().value, db, loss));
  EXPECT_TRUE(gradient_matches("dx", x, dx, loss));
  EXPECT_TRUE(gradient_matches("dh_prev", h, dh, loss));
  EXPECT_TRUE(gradient_matches("dc_prev", c, dc, loss));
}

// BPTT over `steps` steps of K rows, loss = sum_t sum(R_t .* h_t) (+ the final cell state).
void check_bptt(int steps, int k, int in, int hidden, uint64_t seed) {
  Rng rng(seed);
  LstmCell cell("lstm", in, hidden);
  cell.init(rng);
  cell.bias().value = random_matrix(rng, 1, 4 * hidden, 0.3);
  std::vector<Matrix> xs, rs;
  for (int t = 0; t < steps; ++t) {
    xs.push_back(random_matrix(rng, k, in));
    rs.push_back(random_matrix(rng, k, hidden));
  }
  Matrix h0 = random_matrix(rng, k, hidden, 0.5), c0 = random_matrix(rng, k, hidden, 0.5);
  LstmTrace trace;
  auto run = [&](LstmTrace& tr) {
    tr.begin(k, hidden);
    tr.h0 = h0;
    tr.c0 = c0;
    double l = 0.0;
    for (int t = 0; t < steps; ++t)
      l += weighted_sum(rs[static_cast<size_t>(t)], cell.step(xs[static_cast<size_t>(t)], tr));
    return l;
  };
  auto loss = [&] {
    LstmTrace tr;
    return run(tr);
  };
  run(trace);
  ASSERT_EQ(trace.length, steps);
  cell.weight().zero_grad();
  cell.bias().zero_grad();
  std::vector<Matrix> dxs;
  Matrix dh0, dc0;
  cell.backward_through_time(trace, rs, &dxs, &dh0, &dc0);
  const Matrix dw = cell.weight().grad, db = cell.bias().grad;
  EXPECT_TRUE(gradient_matches("dW", cell.weight().value, dw, loss));
  EXPECT_TRUE(gradient_matches("db", cell.bias().value, db, loss));
  EXPECT_TRUE(gradient_matches("dh0", h0, dh0, loss));
  EXPECT_TRUE(gradient_matches("dc0", c0, dc0, loss));
  for (int t : {0, steps / 2, steps - 1})
    EXPECT_TRUE(gradient_matches("dx_" + std::to_string(t), xs[static_cast<size_t>(t)],
                                 dxs[static_cast<size_t>(t)], loss));
}

TEST(NnLstmTest, BackpropagationThroughTimeMatchesFiniteDifferences) { check_bptt(6, 3, 4, 5, 11); }
TEST(NnLstmTest, BackpropagationThroughFiftyRoundsMatchesFiniteDifferences) {
  check_bptt(50, 2, 3, 4, 12);
}

TEST(NnLstmTest, BpttEqualsManualChainOfSingleSteps) {
  // backward_through_time must be exactly the hand-chained single-step backward.
  Rng rng(13);
  LstmCell cell("lstm", 2, 3);
  cell.init(rng);
  LstmTrace trace;
  trace.begin(2, 3);
  std::vector<Matrix> xs, rs;
  for (int t = 0; t < 4; ++t) {
    xs.push_back(random_matrix(rng, 2, 2));
    rs.push_back(random_matrix(rng, 2, 3));
    cell.step(xs.back(), trace);
  }
  cell.weight().zero_grad();
  cell.backward_through_time(trace, rs, nullptr);
  const Matrix bptt = cell.weight().grad;
  cell.weight().zero_grad();
  Matrix dh = Matrix::Zero(2, 3), dc = Matrix::Zero(2, 3), dh_prev, dc_prev;
  LstmBackwardScratch scratch;
  for (int t = 3; t >= 0; --t) {
    dh += rs[static_cast<size_t>(t)];
    cell.backward(trace.step(t), dh, dc, nullptr, &dh_prev, &dc_prev, scratch);
    dh = dh_prev;
    dc = dc_prev;
  }
  EXPECT_MATRIX_NEAR(cell.weight().grad, bptt, 0.0);
}

TEST(NnLstmTest, StateCarriesAcrossStepsAndBeginResetsIt) {
  Rng rng(14);
  LstmCell cell("lstm", 2, 3);
  cell.init(rng);
  const Matrix x = random_matrix(rng, 4, 2);
  LstmTrace trace;
  trace.begin(4, 3, /*record_steps=*/false);
  const Matrix first = cell.step(x, trace);
  const Matrix second = cell.step(x, trace);
  EXPECT_GT((first - second).norm(), 1e-6) << "the same input must give a new h once h, c moved";
  for (int t = 0; t < 10; ++t) cell.step(x, trace);
  EXPECT_LE(trace.steps.size(), 2u) << "an unrecorded trace keeps only two steps";
  trace.begin(4, 3, false);
  EXPECT_MATRIX_NEAR(cell.step(x, trace), first, 0.0);
}

TEST(NnLstmTest, UnrecordedTraceRefusesBptt) {
  LstmCell cell("lstm", 1, 1);
  LstmTrace trace;
  trace.begin(1, 1, false);
  cell.step(Matrix::Zero(1, 1), trace);
  EXPECT_THROW(cell.backward_through_time(trace, {Matrix::Zero(1, 1)}, nullptr), curio::Error);
}

TEST(NnAffinityTest, ExponentOfDistanceOverMaximalDistance) {
  Matrix centres(3, 2);
  centres << 0, 0, 3, 4, 6, 8;  // distances 5, 5, 10
  Matrix alpha;
  spatial_affinity(centres, alpha);
  Matrix expected(3, 3);
  const double e5 = std::exp(-0.5), e10 = std::exp(-1.0);
  expected << 1, e5, e10, e5, 1, e5, e10, e5, 1;
  EXPECT_MATRIX_NEAR(alpha, expected, 1e-15);
}

TEST(NnAffinityTest, SingleObjectAndCoincidentCentresGiveOnes) {
  Matrix one(1, 2);
  one << 0.3, 0.7;
  Matrix alpha;
  spatial_affinity(one, alpha);
  EXPECT_MATRIX_NEAR(alpha, Matrix::Ones(1, 1), 0.0);
  Matrix same(3, 2);
  same << 1, 2, 1, 2, 1, 2;  // d_max = 0
  spatial_affinity(same, alpha);
  EXPECT_MATRIX_NEAR(alpha, Matrix::Ones(3, 3), 0.0);
  EXPECT_TRUE(alpha.allFinite());
}

TEST(NnAffinityTest, RowNormalisedRowsSumToOne) {
  Rng rng(15);
  Matrix alpha;
  spatial_affinity(random_matrix(rng, 6, 2), alpha, /*row_normalize=*/true);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(alpha.row(i).sum(), 1.0, 1e-14);
  EXPECT_THROW(spatial_affinity(Matrix::Zero(3, 3), alpha), curio::Error);
}

void check_gcn(int k, int in, int out, int groups, Activation act, uint64_t seed) {
  Rng rng(seed);
  GraphConv gcn("gcn", in, out, act, groups);
  gcn.init(rng);
  Matrix alpha;
  spatial_affinity(random_matrix(rng, k, 2), alpha);
  Matrix z = random_matrix(rng, k, groups * in);
  const Matrix r = random_matrix(rng, k, groups * out);
  auto loss = [&] {
    GraphConvCache c;
    gcn.forward(alpha, z, c);
    return weighted_sum(r, c.out);
  };
  GraphConvCache cache;
  gcn.forward(alpha, z, cache);
  gcn.weight().zero_grad();
  Matrix dz, dalpha;
  gcn.backward(alpha, z, cache, r, &dz, &dalpha);
  const Matrix dw = gcn.weight().grad;
  EXPECT_TRUE(gradient_matches("dW", gcn.weight().value, dw, loss));
  EXPECT_TRUE(gradient_matches("dz", z, dz, loss));
  EXPECT_TRUE(gradient_matches("dalpha", alpha, dalpha, loss));
}

TEST(NnGraphConvTest, GradientsMatchFiniteDifferencesRelu) {
  check_gcn(5, 4, 3, 1, Activation::kRelu, 16);
}
TEST(NnGraphConvTest, GradientsMatchFiniteDifferencesTanh) {
  check_gcn(4, 3, 5, 1, Activation::kTanh, 17);
}
TEST(NnGraphConvTest, GradientsMatchFiniteDifferencesGrouped) {
  check_gcn(6, 4, 4, 4, Activation::kRelu, 18);
}
TEST(NnGraphConvTest, GradientsMatchFiniteDifferencesSingleNode) {
  check_gcn(1, 3, 2, 1, Activation::kNone, 19);
}

TEST(NnGraphConvTest, ForwardIsAffinityWeightedSumOfProjections) {
  Rng rng(20);
  GraphConv gcn("gcn", 3, 2, Activation::kNone, 2);
  gcn.init(rng);
  Matrix alpha = random_matrix(rng, 4, 4);
  const Matrix z = random_matrix(rng, 4, 6);
  GraphConvCache c;
  gcn.forward(alpha, z, c);
  const Matrix& w = gcn.weight().value;
  for (int i = 0; i < 4; ++i)
    for (int g = 0; g < 2; ++g) {
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(2);
      for (int j = 0; j < 4; ++j)
        sum += alpha(i, j) * (w * z.block(j, 3 * g, 1, 3).transpose()).transpose();
      EXPECT_MATRIX_NEAR(Matrix(c.out.block(i, 2 * g, 1, 2)), Matrix(sum), 1e-13);
    }
}

TEST(NnGraphConvTest, BlocksToRowsRoundTrip) {
  Rng rng(21);
  const Matrix m = random_matrix(rng, 3, 8);
  Matrix rows, back;
  blocks_to_rows(m, 4, rows);
  ASSERT_EQ(rows.rows(), 12);
  ASSERT_EQ(rows.cols(), 2);
  EXPECT_EQ(rows(1 * 4 + 2, 1), m(1, 2 * 2 + 1));
  rows_to_blocks(rows, 4, back);
  EXPECT_MATRIX_NEAR(back, m, 0.0);
}

}  // namespace
}  // namespace curio::nn
