// SPDX-License-Identifier: MIT
// Unit under test: curio::nn::Adam (bias correction, per-step learning rate, reset, layout checks).
#include <cmath>

#include <gtest/gtest.h>

#include <curio/nn/adam.hpp>

#include "support/matrix_near.hpp"
#include "support/nn_grad_check.hpp"

namespace curio::nn {
namespace {

using curio::testing::random_matrix;

// f(w) = 0.5 sum a_i (w_i - c_i)^2 with very different curvatures a_i.
struct Quadratic {
  Matrix a, c;
  double value(const Matrix& w) const { return 0.5 * (a.array() * (w - c).array().square()).sum(); }
  void gradient(const Matrix& w, Matrix& g) const { g = a.array() * (w - c).array(); }
};

TEST(NnAdamTest, ConvergesOnAnIllConditionedQuadratic) {
  Rng rng(1);
  Quadratic q{Matrix(3, 2), random_matrix(rng, 3, 2, 3.0)};
  q.a << 1e-2, 1, 10, 100, 0.5, 3;
  Parameter w("w", 3, 2);
  ParameterSet set;
  set.add(w);
  Adam adam;
  const double start = q.value(w.value);
  for (int t = 0; t < 4000; ++t) {
    q.gradient(w.value, w.grad);
    adam.step(set, 0.05 * std::pow(0.999, t));  // the rate may change every step
  }
  EXPECT_EQ(adam.steps(), 4000);
  EXPECT_LT(q.value(w.value), 1e-8 * start);
  EXPECT_MATRIX_NEAR(w.value, q.c, 1e-3);
}

TEST(NnAdamTest, FirstStepMovesEachEntryByTheLearningRate) {
  // Bias correction makes m_hat = g and v_hat = g^2 at t = 1: the step is lr * g / (|g| + eps).
  Parameter w("w", 1, 3);
  w.grad << 5.0, -1e-3, 0.0;
  ParameterSet set;
  set.add(w);
  Adam adam;
  adam.step(set, 0.1);
  EXPECT_NEAR(w.value(0, 0), -0.1, 1e-9);
  EXPECT_NEAR(w.value(0, 1), 0.1, 1e-6);
  EXPECT_EQ(w.value(0, 2), 0.0);
}

TEST(NnAdamTest, MatchesAHandWrittenReferenceOverSeveralSteps) {
  Rng rng(2);
  Parameter a("a", 2, 2), b("b", 1, 3);
  a.value = random_matrix(rng, 2, 2);
  b.value = random_matrix(rng, 1, 3);
  ParameterSet set;
  set.add(a);
  set.add(b);
  AdamOptions o;
  o.beta1 = 0.8;
  o.beta2 = 0.99;
  o.epsilon = 1e-6;
  o.weight_decay = 0.01;
  Adam adam(o);
  Matrix ra = a.value, rb = b.value, ma = Matrix::Zero(2, 2), va = ma, mb = Matrix::Zero(1, 3),
         vb = mb;
  const double rates[] = {0.1, 0.03, 0.2, 0.01};
  for (int t = 1; t <= 4; ++t) {
    a.grad = random_matrix(rng, 2, 2);
    b.grad = random_matrix(rng, 1, 3);
    auto ref = [&](Matrix& w, Matrix& m, Matrix& v, const Matrix& grad) {
      const Matrix g = grad + o.weight_decay * w;
      m = o.beta1 * m + (1 - o.beta1) * g;
      v = o.beta2 * v + (1 - o.beta2) * Matrix(g.array().square());
      const Matrix m_hat = m / (1 - std::pow(o.beta1, t));
      const Matrix v_hat = v / (1 - std::pow(o.beta2, t));
      w.array() -= rates[t - 1] * m_hat.array() / (v_hat.array().sqrt() + o.epsilon);
    };
    ref(ra, ma, va, a.grad);
    ref(rb, mb, vb, b.grad);
    adam.step(set, rates[t - 1]);
    EXPECT_MATRIX_NEAR(a.value, ra, 1e-14);
    EXPECT_MATRIX_NEAR(b.value, rb, 1e-14);
  }
  EXPECT_MATRIX_NEAR(adam.first_moments()[0], ma, 1e-15);
  EXPECT_MATRIX_NEAR(adam.second_moments()[1], vb, 1e-15);
}

TEST(NnAdamTest, ResetForgetsMomentsAndStepCount) {
  Parameter w("w", 1, 1);
  ParameterSet set;
  set.add(w);
  Adam adam;
  w.grad(0, 0) = 1.0;
  for (int i = 0; i < 5; ++i) adam.step(set, 0.1);
  adam.reset();
  EXPECT_EQ(adam.steps(), 0);
  EXPECT_TRUE(adam.first_moments().empty());
  // After the reset, a step of gradient -1 moves by +lr exactly, like a fresh optimiser;
  // with the old momentum it would still move down.
  const double before = w.value(0, 0);
  w.grad(0, 0) = -1.0;
  adam.step(set, 0.1);
  EXPECT_NEAR(w.value(0, 0) - before, 0.1, 1e-9);
}

TEST(NnAdamTest, WeightDecayPullsTowardsZero) {
  Parameter w("w", 1, 2);
  w.value << 2.0, -3.0;
  ParameterSet set;
  set.add(w);
  AdamOptions o;
  o.weight_decay = 0.1;
  Adam adam(o);
  adam.step(set, 0.01);  // zero loss gradient: only the decay acts
  EXPECT_NEAR(w.value(0, 0), 1.99, 1e-9);
  EXPECT_NEAR(w.value(0, 1), -2.99, 1e-9);
}

TEST(NnAdamTest, RejectsAChangedLayout) {
  Parameter a("a", 2, 2), b("b", 1, 1);
  ParameterSet one, two;
  one.add(a);
  two.add(a);
  two.add(b);
  Adam adam;
  adam.step(one, 0.1);
  EXPECT_THROW(adam.step(two, 0.1), curio::Error);
  a.value.resize(3, 3);
  a.grad.setZero(3, 3);
  EXPECT_THROW(adam.step(one, 0.1), curio::Error);
}

TEST(NnParamTest, ClipGradNormScalesOnlyWhenAboveTheLimit) {
  Parameter a("a", 1, 2), b("b", 1, 1);
  a.grad << 3.0, 0.0;
  b.grad << 4.0;  // joint norm 5
  ParameterSet set;
  set.add(a);
  set.add(b);
  EXPECT_DOUBLE_EQ(clip_grad_norm(set, 10.0), 5.0);
  EXPECT_EQ(a.grad(0, 0), 3.0) << "below the limit nothing changes";
  EXPECT_DOUBLE_EQ(clip_grad_norm(set, 1.0), 5.0);
  EXPECT_NEAR(grad_norm(set), 1.0, 1e-15);
  EXPECT_NEAR(a.grad(0, 0), 0.6, 1e-15);
  EXPECT_NEAR(b.grad(0, 0), 0.8, 1e-15);
  EXPECT_EQ(set.num_scalars(), 3);
  EXPECT_EQ(set.find("b"), &b);
  EXPECT_EQ(set.find("c"), nullptr);
}

}  // namespace
}  // namespace curio::nn
