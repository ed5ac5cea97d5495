// SPDX-License-Identifier: MIT
// Benchmarks of curio::nn at the paper's sizes: the policy network's forward pass per dialog
// round, BPTT over a 50-round dialog, and 50 Adam steps of the attribute heads.
#include <vector>

#include <benchmark/benchmark.h>

#include <curio/nn/adam.hpp>
#include <curio/nn/attribute_heads.hpp>
#include <curio/nn/graph_conv.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/sampling.hpp>
#include <curio/nn/softmax.hpp>

namespace curio::nn {
namespace {

Matrix random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

constexpr int kObjects = 10;  // K
constexpr int kConcepts = 4;  // |A|
constexpr int kRounds = 50;   // T

// Target branch of the paper's policy: K x 32 -> LSTM(32 -> 64) -> K x (4 x 16) -> 2 GCN
// (16 -> 16, shared over the 4 concept blocks) -> (4K) x 16 -> MLP 16-16-1 -> softmax.
struct TargetBranch {
  LstmCell lstm{"lstm", 8 * kConcepts, 64};
  GraphConv gcn1{"tgt.gcn1", 16, 16, Activation::kRelu, kConcepts};
  GraphConv gcn2{"tgt.gcn2", 16, 16, Activation::kRelu, kConcepts};
  Mlp head{"tgt.head", {16, 16, 1}};
  ParameterSet params;
  Matrix alpha, x;
  struct Step {
    GraphConvCache g1, g2;
    Matrix rows;
    MlpCache mlp;
    Vector p, logp;
    int action = 0;
  };
  std::vector<Step> steps{kRounds};
  std::vector<Matrix> dh{kRounds};
  Matrix drows, dblocks, dg1;
  Vector dlogp, dscores;
  LstmTrace trace;
  Rng rng{3};

  TargetBranch() {
    Rng init(1);
    lstm.init(init);
    gcn1.init(init);
    gcn2.init(init);
    head.init(init);
    lstm.collect(params);
    gcn1.collect(params);
    gcn2.collect(params);
    head.collect(params);
    spatial_affinity(random_matrix(init, kObjects, 2), alpha);
    x = random_matrix(init, kObjects, 8 * kConcepts);
    trace.reserve(kRounds);
  }

  void round(Step& s) {
    const Matrix& h = lstm.step(x, trace);
    gcn1.forward(alpha, h, s.g1);
    gcn2.forward(alpha, s.g1.out, s.g2);
    blocks_to_rows(s.g2.out, kConcepts, s.rows);
    head.forward(s.rows, s.mlp);
    softmax(s.mlp.out.col(0), s.p);
    s.action = epsilon_greedy(s.p, 0.1, rng);
  }

  // Policy-gradient backward of sum_t -A_t log p(a_t) over the recorded dialog (A_t = 1).
  void backward(int rounds) {
    for (int t = rounds - 1; t >= 0; --t) {
      Step& s = steps[static_cast<size_t>(t)];
      dlogp.setZero(s.p.size());
      dlogp(s.action) = -1.0;
      log_softmax_backward(s.p, dlogp, dscores);
      head.backward(s.rows, s.mlp, dscores, &drows);
      rows_to_blocks(drows, kConcepts, dblocks);
      gcn2.backward(alpha, s.g1.out, s.g2, dblocks, &dg1);
      gcn1.backward(alpha, trace.step(t).h, s.g1, dg1, &dh[static_cast<size_t>(t)]);
    }
    lstm.backward_through_time(trace, dh, nullptr);
  }
};

void BM_TargetForward(benchmark::State& state) {
  TargetBranch net;
  net.trace.begin(kObjects, 64, /*record_steps=*/false);
  for (auto _ : state) {
    if (net.trace.length == kRounds) net.trace.begin(kObjects, 64, false);
    net.round(net.steps[0]);
    benchmark::DoNotOptimize(net.steps[0].p.data());
  }
  state.counters["params"] = static_cast<double>(net.params.num_scalars());
}
BENCHMARK(BM_TargetForward);

void BM_TargetBpttBackward50(benchmark::State& state) {
  TargetBranch net;
  for (auto _ : state) {
    state.PauseTiming();
    net.trace.begin(kObjects, 64, true);
    for (int t = 0; t < kRounds; ++t) net.round(net.steps[static_cast<size_t>(t)]);
    net.params.zero_grad();
    state.ResumeTiming();
    net.backward(kRounds);
    benchmark::DoNotOptimize(net.params[0].grad.data());
  }
}
BENCHMARK(BM_TargetBpttBackward50)->Unit(benchmark::kMicrosecond);

// A whole A2C-style update of the target branch: 50 recorded rounds, BPTT, one Adam step.
void BM_TargetDialogUpdate50(benchmark::State& state) {
  TargetBranch net;
  Adam adam;
  for (auto _ : state) {
    net.trace.begin(kObjects, 64, true);
    for (int t = 0; t < kRounds; ++t) net.round(net.steps[static_cast<size_t>(t)]);
    net.params.zero_grad();
    net.backward(kRounds);
    adam.step(net.params, 1e-4);
  }
  state.SetItemsProcessed(state.iterations() * kRounds);  // items = dialog rounds
}
BENCHMARK(BM_TargetDialogUpdate50)->Unit(benchmark::kMicrosecond);

// The paper-size policy network (appendix): location MLP 4-4-2, LSTM(32 -> 64) over K rows,
// target branch as above plus a value head on the pooled slots; reference branch on
// (K-1) x 128 rows [h_target, h_j]: GCN 128->64, 64->64, MLP 64-32-1 -> reference scores;
// GCN 128->64, 64->64, mean pool, MLP 64-32-1 -> use-reference logit; value MLP 128-32-1 on
// the pooled reference rows. About 59k parameters.
struct PaperPolicy {
  TargetBranch target;
  Mlp location{"loc", {4, 4, 2}};
  Mlp target_value{"tgt.value", {16, 16, 1}};
  GraphConv ref_gcn1{"ref.gcn1", 128, 64}, ref_gcn2{"ref.gcn2", 64, 64};
  Mlp ref_head{"ref.head", {64, 32, 1}};
  GraphConv use_gcn1{"use.gcn1", 128, 64}, use_gcn2{"use.gcn2", 64, 64};
  Mlp use_head{"use.head", {64, 32, 1}};
  Mlp ref_value{"ref.value", {128, 32, 1}};
  ParameterSet params;
  Matrix boxes, loc, pooled, xref, alpha_ref, use_pooled, ref_pooled;
  MlpCache loc_cache, tv_cache, ref_cache, use_cache, rv_cache;
  GraphConvCache rg1, rg2, ug1, ug2;
  Vector ref_p;

  PaperPolicy() {
    Rng init(2);
    for (Mlp* m : {&location, &target_value, &ref_head, &use_head, &ref_value}) m->init(init);
    for (GraphConv* g : {&ref_gcn1, &ref_gcn2, &use_gcn1, &use_gcn2}) g->init(init);
    params.add(target.params);
    for (Mlp* m : {&location, &target_value, &ref_head, &use_head, &ref_value}) m->collect(params);
    for (GraphConv* g : {&ref_gcn1, &ref_gcn2, &use_gcn1, &use_gcn2}) g->collect(params);
    boxes = random_matrix(init, kObjects, 4);
    xref.resize(kObjects - 1, 128);
    alpha_ref.resize(kObjects - 1, kObjects - 1);
  }

  void round() {
    TargetBranch& t = target;
    location.forward(boxes, loc_cache);
    for (int a = 0; a < kConcepts; ++a) t.x.middleCols(8 * a + 1, 2) = loc_cache.out;
    TargetBranch::Step& s = t.steps[0];
    t.round(s);
    pooled = s.rows.colwise().mean();
    target_value.forward(pooled, tv_cache);
    const int k = s.action / kConcepts;  // slot row k*4 + a -> object k
    const Matrix& h = t.trace.h();
    for (int j = 0, r = 0; j < kObjects; ++j) {
      if (j == k) continue;
      xref.block(r, 0, 1, 64) = h.row(k);
      xref.block(r, 64, 1, 64) = h.row(j);
      for (int i = 0, c = 0; i < kObjects; ++i)
        if (i != k) alpha_ref(r, c++) = t.alpha(j, i);
      ++r;
    }
    ref_gcn1.forward(alpha_ref, xref, rg1);
    ref_gcn2.forward(alpha_ref, rg1.out, rg2);
    ref_head.forward(rg2.out, ref_cache);
    softmax(ref_cache.out.col(0), ref_p);
    use_gcn1.forward(alpha_ref, xref, ug1);
    use_gcn2.forward(alpha_ref, ug1.out, ug2);
    use_pooled = ug2.out.colwise().mean();
    use_head.forward(use_pooled, use_cache);
    ref_pooled = xref.colwise().mean();
    ref_value.forward(ref_pooled, rv_cache);
  }
};

void BM_PaperPolicyForward(benchmark::State& state) {
  PaperPolicy net;
  net.target.trace.begin(kObjects, 64, false);
  for (auto _ : state) {
    if (net.target.trace.length == kRounds) net.target.trace.begin(kObjects, 64, false);
    net.round();
    benchmark::DoNotOptimize(net.ref_p.data());
  }
  state.counters["params"] = static_cast<double>(net.params.num_scalars());
}
BENCHMARK(BM_PaperPolicyForward);

// The visual system's update after an image: 50 full-batch Adam steps of the four heads
// (3, 6, 2, 2 states; hidden 64) on 750 labelled objects with 128-d features.
// Argument 1: HeadsOptions::float_products.
void BM_HeadsTrain50(benchmark::State& state) {
  Rng rng(4);
  const Matrix features = random_matrix(rng, 750, 128);
  const std::vector<int> states = {3, 6, 2, 2};
  std::vector<std::vector<int>> labels(states.size());
  for (size_t c = 0; c < states.size(); ++c)
    for (int r = 0; r < 750; ++r) labels[c].push_back(rng.below(states[c]));
  HeadsOptions options;
  options.float_products = state.range(0) != 0;
  AttributeHeads heads(128, states, options);
  heads.reset(5);
  for (auto _ : state) heads.train(features, labels, {true, true, true, true}, 50, 1e-4);
}
BENCHMARK(BM_HeadsTrain50)->ArgName("float")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_HeadsPredict750(benchmark::State& state) {
  Rng rng(6);
  const Matrix features = random_matrix(rng, 750, 128);
  AttributeHeads heads(128, {3, 6, 2, 2});
  heads.reset(7);
  std::vector<Matrix> out;
  for (auto _ : state) {
    heads.predict(features, out);
    benchmark::DoNotOptimize(out[0].data());
  }
}
BENCHMARK(BM_HeadsPredict750)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace curio::nn
