// SPDX-License-Identifier: MIT
// Unit under test: curio::nn's no-allocation promise: once buffers are warm, a policy-style
// round (LSTM step + 2 GCN + MLP + softmax) and a recorded 50-round BPTT allocate nothing.
// This program replaces malloc/calloc/realloc with counting wrappers around glibc's own
// allocator (Eigen and operator new both end in malloc), so it must stay its own binary.
#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "support/malloc_counter.hpp"

#include <curio/nn/graph_conv.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/softmax.hpp>

#include "support/nn_grad_check.hpp"

using curio::testing::AllocationCounter;

namespace curio::nn {
namespace {

using curio::testing::random_matrix;

TEST(NnAllocTest, CounterSeesEigenAndNewAllocations) {
  long n;
  {
    AllocationCounter counter;
    Matrix m(50, 50);
    m.setZero();
    std::vector<int> v(100);
    n = counter.count();
    EXPECT_GT(m.size() + static_cast<Eigen::Index>(v.size()), 0);
  }
  EXPECT_GE(n, 2) << "the counting malloc is not in use: this test would prove nothing";
}

// The target branch of the paper's policy: K x 32 -> LSTM 64 -> K x (4 x 16) -> 2 GCN ->
// (4K) x 16 -> MLP 16-16-1 -> softmax over 4K slots.
struct TargetBranch {
  static constexpr int kK = 10;
  LstmCell lstm{"lstm", 32, 64};
  GraphConv gcn1{"gcn1", 16, 16, Activation::kRelu, 4}, gcn2{"gcn2", 16, 16, Activation::kRelu, 4};
  Mlp head{"head", {16, 16, 1}};
  Matrix alpha, x, rows, dscores, drows, dblocks, dg1;
  Vector p;
  struct Step {
    GraphConvCache g1, g2;
    Matrix rows;
    MlpCache mlp;
  };
  std::vector<Step> steps;
  std::vector<Matrix> dh;
  LstmTrace trace;

  TargetBranch() {
    Rng rng(1);
    lstm.init(rng);
    gcn1.init(rng);
    gcn2.init(rng);
    head.init(rng);
    spatial_affinity(random_matrix(rng, kK, 2), alpha);
    x = random_matrix(rng, kK, 32);
    steps.resize(50);
    dh.resize(50);
    trace.reserve(50);
  }

  // One round; `t` picks the cache slot (0 for inference).
  void round(int t) {
    Step& s = steps[static_cast<size_t>(t)];
    const Matrix& h = lstm.step(x, trace);
    gcn1.forward(alpha, h, s.g1);
    gcn2.forward(alpha, s.g1.out, s.g2);
    blocks_to_rows(s.g2.out, 4, s.rows);
    head.forward(s.rows, s.mlp);
    softmax(s.mlp.out.col(0), p);
  }

  void backward(int rounds) {
    for (int t = rounds - 1; t >= 0; --t) {
      Step& s = steps[static_cast<size_t>(t)];
      dscores = s.mlp.out;  // any upstream gradient of the right shape
      head.backward(s.rows, s.mlp, dscores, &drows);
      rows_to_blocks(drows, 4, dblocks);
      gcn2.backward(alpha, s.g1.out, s.g2, dblocks, &dg1);
      gcn1.backward(alpha, trace.step(t).h, s.g1, dg1, &dh[static_cast<size_t>(t)]);
    }
    lstm.backward_through_time(trace, dh, nullptr);
  }
};

TEST(NnAllocTest, InferenceRoundsAllocateNothingOnceWarm) {
  TargetBranch net;
  net.trace.begin(TargetBranch::kK, 64, /*record_steps=*/false);
  for (int t = 0; t < 3; ++t) net.round(0);  // warm-up: buffers take their sizes
  net.trace.begin(TargetBranch::kK, 64, false);
  AllocationCounter counter;
  for (int t = 0; t < 50; ++t) net.round(0);
  EXPECT_EQ(counter.count(), 0) << "allocations in 50 inference rounds";
}

TEST(NnAllocTest, RecordedDialogAndBpttAllocateNothingOnceWarm) {
  TargetBranch net;
  for (int episode = 0; episode < 2; ++episode) {
    net.trace.begin(TargetBranch::kK, 64, /*record_steps=*/true);
    long n = 0;
    {
      AllocationCounter counter;
      for (int t = 0; t < 50; ++t) net.round(t);
      net.backward(50);
      n = counter.count();
    }
    if (episode == 1) {
      EXPECT_EQ(n, 0) << "allocations in a warm 50-round forward + BPTT";
    }
  }
}

}  // namespace
}  // namespace curio::nn
