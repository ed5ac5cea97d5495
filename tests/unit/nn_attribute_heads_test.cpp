// SPDX-License-Identifier: MIT
// Unit under test: curio::nn::AttributeHeads (per-concept MLP classifiers trained with Adam).
#include <cstring>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <curio/nn/attribute_heads.hpp>

#include "support/matrix_near.hpp"
#include "support/nn_grad_check.hpp"

namespace curio::nn {
namespace {

using curio::testing::gradient_matches;
using curio::testing::random_matrix;

// Objects with one state per concept; feature = sum over concepts of a random embedding of
// the state, plus noise: linearly separable per concept with a wide margin.
struct Synthetic {
  Matrix features;
  std::vector<std::vector<int>> labels;  // [concept][row]
};

Synthetic make_problem(const std::vector<int>& states, int dim, int n, uint64_t seed,
                       uint64_t embedding_seed = 99) {
  Rng emb_rng(embedding_seed);
  std::vector<Matrix> embeddings;
  for (int s : states) embeddings.push_back(random_matrix(emb_rng, s, dim));
  Rng rng(seed);
  Synthetic p;
  p.features = random_matrix(rng, n, dim, 0.3);
  p.labels.assign(states.size(), std::vector<int>(static_cast<size_t>(n)));
  for (int r = 0; r < n; ++r)
    for (size_t c = 0; c < states.size(); ++c) {
      const int y = rng.below(states[c]);
      p.labels[c][static_cast<size_t>(r)] = y;
      p.features.row(r) += embeddings[c].row(y);
    }
  return p;
}

double accuracy(const Matrix& probs, const std::vector<int>& labels) {
  int right = 0;
  for (Eigen::Index r = 0; r < probs.rows(); ++r) {
    Eigen::Index best;
    probs.row(r).maxCoeff(&best);
    right += best == labels[static_cast<size_t>(r)] ? 1 : 0;
  }
  return static_cast<double>(right) / static_cast<double>(probs.rows());
}

bool same_weights(AttributeHeads& a, AttributeHeads& b, int c) {
  const ParameterSet pa = a.parameters(c), pb = b.parameters(c);
  for (int i = 0; i < pa.size(); ++i)
    if (pa[i].value != pb[i].value) return false;
  return true;
}

const std::vector<int> kStates = {3, 6, 2, 2};  // shape, colour, material, size

TEST(NnAttributeHeadsTest, LearnsASeparableProblem) {
  const Synthetic train = make_problem(kStates, 32, 600, 1);
  const Synthetic test = make_problem(kStates, 32, 400, 2);
  AttributeHeads heads(32, kStates);
  heads.reset(7);
  std::vector<Matrix> before;
  heads.predict(test.features, before);
  heads.train(train.features, train.labels, {true, true, true, true}, 150, 1e-2);
  std::vector<Matrix> probs;
  heads.predict(test.features, probs);
  ASSERT_EQ(probs.size(), 4u);
  for (int c = 0; c < 4; ++c) {
    ASSERT_EQ(probs[static_cast<size_t>(c)].rows(), 400);
    ASSERT_EQ(probs[static_cast<size_t>(c)].cols(), kStates[static_cast<size_t>(c)]);
    EXPECT_LT(accuracy(before[static_cast<size_t>(c)], test.labels[static_cast<size_t>(c)]), 0.8)
        << "untrained heads should not already know concept " << c;
    EXPECT_GT(accuracy(probs[static_cast<size_t>(c)], test.labels[static_cast<size_t>(c)]), 0.95)
        << "concept " << c;
    for (int r = 0; r < 400; ++r)
      EXPECT_NEAR(probs[static_cast<size_t>(c)].row(r).sum(), 1.0, 1e-12);
  }
}

TEST(NnAttributeHeadsTest, MiniBatchesLearnToo) {
  const Synthetic train = make_problem(kStates, 32, 600, 3);
  const Synthetic test = make_problem(kStates, 32, 300, 4);
  HeadsOptions o;
  o.batch_size = 64;
  AttributeHeads heads(32, kStates, o);
  heads.reset(8);
  heads.train(train.features, train.labels, {true, true, true, true}, 300, 1e-2);
  std::vector<Matrix> probs;
  heads.predict(test.features, probs);
  for (int c = 0; c < 4; ++c)
    EXPECT_GT(accuracy(probs[static_cast<size_t>(c)], test.labels[static_cast<size_t>(c)]), 0.95);
}

// reset() zeroes the output layer (an untrained head predicts uniform), where the hidden
// layer's gradient vanishes: gradient checks move every parameter to a generic point first.
void move_to_generic_point(AttributeHeads& heads, uint64_t seed) {
  Rng rng(seed);
  for (int c = 0; c < heads.num_concepts(); ++c)
    for (Parameter* q : heads.parameters(c))
      q->value = random_matrix(rng, static_cast<int>(q->value.rows()),
                               static_cast<int>(q->value.cols()), 0.3);
}

// Two heads with the same generic weights (32 features), one computing in double, one with
// float products.
std::pair<AttributeHeads, AttributeHeads> double_and_float_heads(uint64_t seed) {
  HeadsOptions fast;
  fast.float_products = true;
  std::pair<AttributeHeads, AttributeHeads> p{AttributeHeads(32, kStates),
                                              AttributeHeads(32, kStates, fast)};
  for (AttributeHeads* h : {&p.first, &p.second}) {
    h->reset(seed);
    move_to_generic_point(*h, seed + 1);
  }
  return p;
}

TEST(NnAttributeHeadsTest, AFreshHeadPredictsUniformForEveryBox) {
  const Synthetic data = make_problem(kStates, 32, 50, 14);
  AttributeHeads heads(32, kStates);
  heads.reset(3);
  std::vector<Eigen::MatrixXd> probs;
  heads.predict(data.features * 100.0, probs);  // large inputs: no confident guess even so
  for (int c = 0; c < 4; ++c)
    EXPECT_LT((probs[static_cast<size_t>(c)].array() - 1.0 / kStates[static_cast<size_t>(c)])
                  .abs()
                  .maxCoeff(),
              1e-12);
}

TEST(NnAttributeHeadsTest, FloatPredictionsAreNearlyTheDoubleOnes) {
  const Synthetic data = make_problem(kStates, 32, 200, 15);
  auto [exact, approx] = double_and_float_heads(4);
  std::vector<Eigen::MatrixXd> pe, pa;
  exact.predict(data.features, pe);
  approx.predict(data.features, pa);
  for (int c = 0; c < 4; ++c) {
    const double gap =
        (pe[static_cast<size_t>(c)] - pa[static_cast<size_t>(c)]).cwiseAbs().maxCoeff();
    EXPECT_LT(gap, 1e-5) << "concept " << c;
    EXPECT_GT(pe[static_cast<size_t>(c)].maxCoeff() - pe[static_cast<size_t>(c)].minCoeff(), 0.1);
  }
}

TEST(NnAttributeHeadsTest, FloatProductsGiveNearlyTheDoubleGradientAndStillLearn) {
  const Synthetic train = make_problem(kStates, 32, 600, 12);
  const Synthetic test = make_problem(kStates, 32, 300, 13);
  auto [exact, approx] = double_and_float_heads(21);
  for (int c = 0; c < 4; ++c) {
    const double l_exact =
        exact.loss_and_gradient(train.features, train.labels[static_cast<size_t>(c)], c);
    const double l_approx =
        approx.loss_and_gradient(train.features, train.labels[static_cast<size_t>(c)], c);
    EXPECT_NEAR(l_exact, l_approx, 1e-5 * l_exact);
    const ParameterSet pe = exact.parameters(c), pa = approx.parameters(c);
    for (int i = 0; i < pe.size(); ++i) {
      const double scale = pe[i].grad.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.0);
      EXPECT_LT((pe[i].grad - pa[i].grad).cwiseAbs().maxCoeff() / scale, 1e-5) << pe[i].name;
    }
  }
  approx.train(train.features, train.labels, {true, true, true, true}, 150, 1e-2);
  std::vector<Matrix> probs;
  approx.predict(test.features, probs);
  for (int c = 0; c < 4; ++c)
    EXPECT_GT(accuracy(probs[static_cast<size_t>(c)], test.labels[static_cast<size_t>(c)]), 0.95);
  AttributeHeads loaded;
  loaded.load(approx.save());
  EXPECT_TRUE(loaded.options().float_products);
}

TEST(NnAttributeHeadsTest, InactiveConceptIsNotTouched) {
  const Synthetic train = make_problem(kStates, 16, 100, 5);
  AttributeHeads heads(16, kStates), untouched(16, kStates);
  heads.reset(9);
  untouched.reset(9);
  heads.train(train.features, train.labels, {true, false, true, true}, 20, 1e-2);
  EXPECT_TRUE(same_weights(heads, untouched, 1)) << "the inactive concept's weights changed";
  EXPECT_EQ(heads.optimizer(1).steps(), 0);
  EXPECT_FALSE(same_weights(heads, untouched, 0));
  EXPECT_EQ(heads.optimizer(0).steps(), 20);
  // An active concept without any label is not stepped either.
  std::vector<std::vector<int>> none = train.labels;
  none[2].assign(100, -1);
  heads.train(train.features, none, {true, true, true, true}, 5, 1e-2);
  EXPECT_EQ(heads.optimizer(2).steps(), 20);
  EXPECT_EQ(heads.optimizer(1).steps(), 5);
}

TEST(NnAttributeHeadsTest, UnlabelledRowsDoNotContributeToTheGradient) {
  const Synthetic p = make_problem(kStates, 8, 40, 6);
  std::vector<int> labels = p.labels[1];
  Matrix features = p.features;
  std::vector<int> kept;
  for (int r = 0; r < 40; ++r) {
    if (r % 3 == 0) {
      labels[static_cast<size_t>(r)] = -1;
      features.row(r).setConstant(1e3);  // would dominate the gradient if it counted
    } else {
      kept.push_back(r);
    }
  }
  Matrix subset(static_cast<Eigen::Index>(kept.size()), 8);
  std::vector<int> subset_labels;
  for (size_t i = 0; i < kept.size(); ++i) {
    subset.row(static_cast<Eigen::Index>(i)) = features.row(kept[i]);
    subset_labels.push_back(labels[static_cast<size_t>(kept[i])]);
  }
  AttributeHeads heads(8, kStates, HeadsOptions{6, 0.0, 0});
  heads.reset(10);
  move_to_generic_point(heads, 11);
  const double loss_all = heads.loss_and_gradient(features, labels, 1);
  std::vector<Matrix> grads_all;
  for (Parameter* q : heads.parameters(1)) grads_all.push_back(q->grad);
  const double loss_subset = heads.loss_and_gradient(subset, subset_labels, 1);
  EXPECT_NEAR(loss_all, loss_subset, 1e-14);
  const ParameterSet set = heads.parameters(1);
  for (int i = 0; i < set.size(); ++i)
    EXPECT_MATRIX_NEAR(grads_all[static_cast<size_t>(i)], set[i].grad, 1e-14);
  // And the gradient itself is right (finite differences on every parameter of the head).
  // (The loss callback overwrites the gradients, so take them all before checking any.)
  heads.loss_and_gradient(features, labels, 1);
  std::vector<Matrix> analytic;
  for (Parameter* q : heads.parameters(1)) analytic.push_back(q->grad);
  for (int i = 0; i < set.size(); ++i)
    EXPECT_TRUE(gradient_matches(set[i].name, set[i].value, analytic[static_cast<size_t>(i)],
                                 [&] { return heads.loss_and_gradient(features, labels, 1); }));
}

TEST(NnAttributeHeadsTest, MomentsPersistAcrossTrainCallsUntilReset) {
  const Synthetic p = make_problem(kStates, 16, 60, 7);
  const std::vector<bool> all(4, true);
  AttributeHeads split(16, kStates), whole(16, kStates), restarted(16, kStates);
  for (AttributeHeads* h : {&split, &whole, &restarted}) h->reset(11);
  split.train(p.features, p.labels, all, 2, 1e-3);
  split.train(p.features, p.labels, all, 3, 1e-3);
  whole.train(p.features, p.labels, all, 5, 1e-3);
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(same_weights(split, whole, c)) << "concept " << c;
  EXPECT_EQ(split.optimizer(0).steps(), 5);
  // Restarting the optimiser between the calls (momentum lost) ends elsewhere, so the
  // equality above really depends on the moments being kept.
  restarted.train(p.features, p.labels, all, 2, 1e-3);
  AttributeHeads fresh_optimiser(16, kStates);
  fresh_optimiser.load(restarted.save());
  for (int c = 0; c < 4; ++c) fresh_optimiser.clear_optimizer(c);
  fresh_optimiser.train(p.features, p.labels, all, 3, 1e-3);
  EXPECT_FALSE(same_weights(fresh_optimiser, whole, 0));
  // reset() clears the optimisers.
  split.reset(11);
  EXPECT_EQ(split.optimizer(0).steps(), 0);
  AttributeHeads initial(16, kStates);
  initial.reset(11);
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(same_weights(split, initial, c));
}

TEST(NnAttributeHeadsTest, SameSeedSameResultDifferentSeedDifferent) {
  const Synthetic p = make_problem(kStates, 16, 80, 8);
  HeadsOptions o;
  o.batch_size = 10;
  AttributeHeads a(16, kStates, o), b(16, kStates, o), c(16, kStates, o);
  a.reset(1);
  b.reset(1);
  c.reset(2);
  for (AttributeHeads* h : {&a, &b, &c})
    h->train(p.features, p.labels, {true, true, true, true}, 10, 1e-2);
  EXPECT_EQ(a.save(), b.save());
  EXPECT_FALSE(same_weights(a, c, 0));
}

TEST(NnAttributeHeadsTest, SaveLoadRoundTripPredictsAndTrainsIdentically) {
  const Synthetic p = make_problem(kStates, 16, 80, 9);
  HeadsOptions o;
  o.batch_size = 16;
  o.hidden = 12;
  o.weight_decay = 1e-4;
  AttributeHeads heads(16, kStates, o);
  heads.reset(3);
  heads.train(p.features, p.labels, {true, true, false, true}, 7, 1e-2);
  const std::string blob = heads.save();
  AttributeHeads loaded;
  loaded.load(blob);
  EXPECT_EQ(loaded.num_concepts(), 4);
  EXPECT_EQ(loaded.feature_dim(), 16);
  EXPECT_EQ(loaded.options().hidden, 12);
  std::vector<Matrix> pa, pb;
  heads.predict(p.features, pa);
  loaded.predict(p.features, pb);
  for (int c = 0; c < 4; ++c)
    EXPECT_MATRIX_NEAR(pa[static_cast<size_t>(c)], pb[static_cast<size_t>(c)], 0.0);
  // Adam moments and the mini-batch sampler came along: continuing gives the same result.
  heads.train(p.features, p.labels, {true, true, true, true}, 5, 1e-2);
  loaded.train(p.features, p.labels, {true, true, true, true}, 5, 1e-2);
  EXPECT_EQ(heads.save(), loaded.save());
}

TEST(NnAttributeHeadsTest, BadBlobsAreRejectedAndLeaveTheHeadsUnchanged) {
  AttributeHeads heads(4, {2, 3});
  heads.reset(4);
  const std::string good = heads.save();
  std::string corrupt = good;
  corrupt[corrupt.size() / 2] ^= 1;
  AttributeHeads other(4, {2, 3});
  other.reset(5);
  const std::string before = other.save();
  EXPECT_THROW(other.load(corrupt), curio::Error);
  std::string future = good;
  future[8] = 9;
  try {
    other.load(future);
    ADD_FAILURE() << "a version-9 blob was accepted";
  } catch (const curio::Error& e) {
    EXPECT_NE(std::string(e.what()).find("format version 9"), std::string::npos) << e.what();
  }
  EXPECT_EQ(other.save(), before);
}

TEST(NnAttributeHeadsTest, RejectsBadShapesAndLabels) {
  EXPECT_THROW(AttributeHeads(0, {2}), curio::Error);
  EXPECT_THROW(AttributeHeads(4, {2, 1}), curio::Error);
  AttributeHeads heads(4, {2, 3});
  heads.reset(1);
  std::vector<Matrix> out;
  EXPECT_THROW(heads.predict(Matrix::Zero(3, 5), out), curio::Error);
  const Matrix x = Matrix::Zero(3, 4);
  EXPECT_THROW(heads.train(x, {{0, 1, 0}}, {true}, 1, 1e-3), curio::Error);
  EXPECT_THROW(heads.train(x, {{0, 1, 0}, {0, 1}}, {true, true}, 1, 1e-3), curio::Error);
  EXPECT_THROW(heads.train(x, {{0, 2, 0}, {0, 1, 2}}, {true, true}, 1, 1e-3), curio::Error);
}

}  // namespace
}  // namespace curio::nn
