// SPDX-License-Identifier: MIT
// Units under test: the baseline question policies (plug-ins random, entropy,
// entropy_context and belief_greedy, loaded from the build tree like an experiment slot).
// Each test checks a quantitative consequence of the formula written in the plug-in's
// header comment: choice frequencies against the formula's probabilities (tolerance: five
// binomial standard deviations of the sample), exact references, exact deterministic picks.
// Every Rng is seeded, so the tests are deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <curio/core/composer.hpp>
#include <curio/engine/config/experiment.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/policy_util.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

// Concepts of the Standard schema (tests/support/fixtures.hpp), in schema order.
constexpr int kSize = 0, kColor = 1, kMaterial = 2, kShape = 3;

const PluginRegistry& registry() {
  static const PluginRegistry r({CURIO_TEST_PLUGIN_DIR});
  return r;
}

// A configured instance, bound the way the engine binds an experiment's policy slot.
PluginPtr<Policy> make_policy(const std::string& type, const std::string& params = "{}") {
  PluginSlot slot;
  slot.type = type;
  slot.label = type;
  slot.params = YAML::Load(params);
  slot.file = "baselines.yaml";
  const BoundPlugin bound(registry(), PluginKind::policy, slot, "policies.0", ".", "");
  return bound.make_policy(7);
}

// The ConfigError text configure() gives for `params`, or "" when it accepts them.
std::string config_error(const std::string& type, const std::string& params) {
  try {
    make_policy(type, params);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// One image as a policy sees it: boxes, the graph memory and the engine's composer.
struct Image {
  explicit Image(std::vector<Box> b) : boxes(std::move(b)) {
    memory.reset(*schema, static_cast<int>(boxes.size()));
    composer.bind(*schema, memory, boxes, width, height);
  }
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;

  RoundState state() {
    RoundState s;
    s.memory = &memory;
    s.boxes = &boxes;
    s.image_width = width;
    s.image_height = height;
    s.composer = &composer;
    return s;
  }
  void know(int k, int a, int state) { memory.apply_answer(k, a, state); }
  void know_all(int k) {
    for (int a = 0; a < memory.num_concepts(); ++a) know(k, a, 0);
  }
  int unknown_concepts(int k) const {
    int n = 0;
    for (int a = 0; a < memory.num_concepts(); ++a) n += memory.is_one_hot(k, a) ? 0 : 1;
    return n;
  }
  int objects() const { return memory.num_objects(); }
  int concepts() const { return memory.num_concepts(); }

  std::shared_ptr<const AttributeSchema> schema = testing::standard_schema();
  std::vector<Box> boxes;
  GraphMemory memory;
  BeliefComposer composer;
  int width = 480, height = 320;
};

// Four objects (fixtures.hpp), box centres (60,160) (220,240) (420,85) (310,170); d_max =
// d_02 = 367.7 and the spatial affinities exp(-d_kj / d_max) are
//   a01 = 0.6148  a02 = 0.3679  a03 = 0.5064  a12 = 0.5025  a13 = 0.7334  a23 = 0.6852.
std::vector<Box> four_boxes() { return testing::boxes_of(testing::four_object_scene()); }

// Choice counts over cells (target, concept, reference + 1).
struct Histogram {
  Histogram(int k, int a)
      : objects(k), concepts(a), counts(static_cast<size_t>(k) * a * (k + 1), 0) {}
  size_t cell(int target, int concept_index, int reference) const {
    return (static_cast<size_t>(target) * concepts + concept_index) * (objects + 1) +
           (reference + 1);
  }
  std::string describe(size_t cell) const {
    const int ref = static_cast<int>(cell % (objects + 1)) - 1;
    const size_t slot = cell / (objects + 1);
    std::ostringstream s;
    s << "target " << slot / concepts << ", concept " << slot % concepts << ", reference " << ref;
    return s.str();
  }
  int objects, concepts;
  std::vector<int> counts;
  int draws = 0;
  int illegal = 0;  // out-of-range indices or a reference equal to the target
};

Histogram sample(Policy& policy, Image& image, int draws, uint64_t seed) {
  Histogram h(image.objects(), image.concepts());
  Rng rng(seed);
  const RoundState state = image.state();
  for (int i = 0; i < draws; ++i) {
    const QuestionChoice c = policy.choose(state, rng);
    if (c.target < 0 || c.target >= h.objects || c.concept_index < 0 ||
        c.concept_index >= h.concepts || c.reference < -1 || c.reference >= h.objects ||
        c.reference == c.target) {
      ++h.illegal;
      continue;
    }
    ++h.counts[h.cell(c.target, c.concept_index, c.reference)];
  }
  h.draws = draws;
  return h;
}

// Expected probabilities over the same cells.
struct Expected {
  explicit Expected(const Histogram& h) : of(h), p(h.counts.size(), 0.0) {}
  void set(int target, int concept_index, int reference, double value) {
    p[of.cell(target, concept_index, reference)] = value;
  }
  const Histogram& of;
  std::vector<double> p;
};

// Every cell within 5 sigma (+1 for discreteness) of draws * p; a cell of probability 0
// must stay empty.
void expect_frequencies(const Histogram& h, const Expected& e) {
  double total = 0.0;
  for (double v : e.p) total += v;
  ASSERT_NEAR(total, 1.0, 1e-9) << "the test's expected probabilities do not sum to 1";
  EXPECT_EQ(h.illegal, 0) << "illegal choices";
  const double n = h.draws;
  for (size_t c = 0; c < h.counts.size(); ++c) {
    const double p = e.p[c];
    if (p == 0.0) {
      EXPECT_EQ(h.counts[c], 0) << h.describe(c) << " has probability 0";
    } else {
      const double tolerance = 5.0 * std::sqrt(n * p * (1.0 - p)) + 1.0;
      EXPECT_NEAR(h.counts[c], n * p, tolerance) << h.describe(c) << ": p = " << p;
    }
  }
}

// ---------------------------------------------------------------------------------------
// random: k ~ U{0..K-1}, a ~ U{0..|A|-1}, a reference with probability 1/2 (K > 1), then
// j ~ U({0..K-1} \ {k}); beliefs ignored.

TEST(RandomPolicyTest, TargetConceptAndReferenceAreUniformAndTheCoinIsFair) {
  Image image(four_boxes());
  image.know_all(0);  // known entries are not avoided
  image.know(2, kColor, 1);
  auto policy = make_policy("random");
  const Histogram h = sample(*policy, image, 200000, 11);
  Expected e(h);
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a) {
      e.set(k, a, -1, 1.0 / 4 * 1.0 / 4 * 0.5);  // 1/32
      for (int j = 0; j < 4; ++j)
        if (j != k) e.set(k, a, j, 1.0 / 4 * 1.0 / 4 * 0.5 / 3);  // 1/96
    }
  expect_frequencies(h, e);
}

TEST(RandomPolicyTest, OneHopOffAndSingleObjectGiveZeroHopOnly) {
  {
    Image image(four_boxes());
    auto policy = make_policy("random", "{one_hop: false}");
    EXPECT_FALSE(policy->traits().asks_one_hop);
    const Histogram h = sample(*policy, image, 40000, 12);
    Expected e(h);
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 4; ++a) e.set(k, a, -1, 1.0 / 16);
    expect_frequencies(h, e);
  }
  {
    Image image({Box{100, 100, 150, 150}});  // K = 1: no coin flip at all
    auto policy = make_policy("random");
    const Histogram h = sample(*policy, image, 20000, 13);
    Expected e(h);
    for (int a = 0; a < 4; ++a) e.set(0, a, -1, 1.0 / 4);
    expect_frequencies(h, e);
  }
}

TEST(RandomPolicyTest, OneHopMustBeABoolean) {
  EXPECT_THROW(make_policy("random", "{one_hop: sometimes}"), ConfigError);
}

// ---------------------------------------------------------------------------------------
// entropy: P(k, a) ∝ H(p_k^a) (known: never); a reference with probability reference_rate;
// P(j | k) ∝ 1 - U_j + 1e-3, j != k. Memory entries are uniform (H = log n_a) or one-hot.

// P(k, a) and P(j | k) of the header, from which entries are unknown.
Expected entropy_expectation(const Image& image, const Histogram& h, double reference_rate) {
  const int objects = image.objects(), concepts = image.concepts();
  std::vector<double> w(static_cast<size_t>(objects) * concepts, 0.0);
  double total = 0.0;
  for (int k = 0; k < objects; ++k)
    for (int a = 0; a < concepts; ++a)
      if (!image.memory.is_one_hot(k, a))
        total += w[k * concepts + a] =
            std::log(static_cast<double>(image.schema->concepts[a].size()));
  std::vector<double> ref_w(objects);
  for (int j = 0; j < objects; ++j)
    ref_w[j] = 1.0 - static_cast<double>(image.unknown_concepts(j)) / concepts + 1e-3;
  Expected e(h);
  for (int k = 0; k < objects; ++k)
    for (int a = 0; a < concepts; ++a) {
      const double p_slot = total > 0 ? w[k * concepts + a] / total : 1.0 / (objects * concepts);
      double ref_total = 0.0;
      for (int j = 0; j < objects; ++j) ref_total += j != k ? ref_w[j] : 0.0;
      e.set(k, a, -1, p_slot * (objects > 1 ? 1.0 - reference_rate : 1.0));
      for (int j = 0; j < objects; ++j)
        if (j != k) e.set(k, a, j, p_slot * reference_rate * ref_w[j] / ref_total);
    }
  return e;
}

TEST(EntropyPolicyTest, TargetsFollowEntropyReferencesFollowReliability) {
  Image image(four_boxes());
  image.know_all(0);        // U_0 = 0: never a target, the likeliest reference
  image.know(1, kSize, 1);  // U_1 = 1/2: material (log 2) and shape (log 3) unknown
  image.know(1, kColor, 2);
  image.know(3, kShape, 0);  // U_3 = 3/4; object 2 wholly unknown, U_2 = 1
  auto policy = make_policy("entropy", "{reference_rate: 0.3}");
  const Histogram h = sample(*policy, image, 200000, 21);
  const Expected e = entropy_expectation(image, h, 0.3);
  // Spot values: P(2, color) = log 6 / (log 2 + log 3 + 2 log 2 + log 6 + log 3 + 2 log 2
  // + log 6) and, for target 1, reference weights 1.001 : 0.001 : 0.251 for objects 0, 2, 3.
  const double sum_h = 5 * std::log(2.0) + 2 * std::log(3.0) + 2 * std::log(6.0);
  EXPECT_NEAR(e.p[h.cell(2, kColor, -1)], std::log(6.0) / sum_h * 0.7, 1e-12);
  EXPECT_NEAR(e.p[h.cell(1, kShape, 0)], std::log(3.0) / sum_h * 0.3 * 1.001 / 1.253, 1e-12);
  expect_frequencies(h, e);
  for (int a = 0; a < 4; ++a)  // known entries are never targets
    for (int j = -1; j < 4; ++j) EXPECT_EQ(h.counts[h.cell(0, a, j)], 0);
  EXPECT_EQ(h.counts[h.cell(1, kSize, -1)] + h.counts[h.cell(3, kShape, -1)], 0);
}

TEST(EntropyPolicyTest, WhollyUnknownReferencesKeepTheirEpsilonChance) {
  Image image(four_boxes());
  image.know_all(0);  // references for any target: 1.001 for object 0, 0.001 for the others
  auto policy = make_policy("entropy", "{reference_rate: 1}");
  const int draws = 200000;
  const Histogram h = sample(*policy, image, draws, 22);
  expect_frequencies(h, entropy_expectation(image, h, 1.0));
  // Aggregated so that eps itself is measured: P(reference is wholly unknown) = 0.002 / 1.003.
  int unknown_refs = 0;
  for (int k = 1; k < 4; ++k)
    for (int a = 0; a < 4; ++a) {
      EXPECT_EQ(h.counts[h.cell(k, a, -1)], 0) << "reference_rate 1 always grounds";
      for (int j = 1; j < 4; ++j)
        if (j != k) unknown_refs += h.counts[h.cell(k, a, j)];
    }
  const double p = 0.002 / 1.003;
  EXPECT_NEAR(unknown_refs, draws * p, 5 * std::sqrt(draws * p * (1 - p)));
}

TEST(EntropyPolicyTest, EverythingKnownFallsBackToUniformTargets) {
  Image image(four_boxes());
  for (int k = 0; k < 4; ++k) image.know_all(k);
  auto policy = make_policy("entropy");  // reference_rate 0.5 by default
  const Histogram h = sample(*policy, image, 80000, 23);
  Expected e(h);
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a) {
      e.set(k, a, -1, 1.0 / 16 * 0.5);
      for (int j = 0; j < 4; ++j)
        if (j != k) e.set(k, a, j, 1.0 / 16 * 0.5 / 3);
    }
  expect_frequencies(h, e);
}

// Every entry of `image` answered except (k, a), which the visual system set one-hot at
// `state` from a belief of `p` there (the rest spread evenly); `visual` gets that belief.
void all_answered_but_one_vision_belief(Image& image, VisualGraph& visual, int k, int a, int state,
                                        double p) {
  for (int j = 0; j < image.objects(); ++j) image.know_all(j);
  visual.resize(*image.schema, image.objects());
  auto row = visual.row(k, a);
  row.setConstant((1 - p) / (row.size() - 1));
  row(state) = p;
  image.memory.set_one_hot(k, a, state, BeliefSource::bottom_up);
}

// question_vision: a belief the visual system set is still a target, in proportion to the
// entropy of the visual belief it came from; an answered one never is.
TEST(EntropyPolicyTest, QuestionVisionWeighsVisionBeliefsByTheirVisualEntropy) {
  Image image(four_boxes());
  VisualGraph visual;
  all_answered_but_one_vision_belief(image, visual, 2, kColor, 3, 0.9);
  RoundState s = image.state();
  s.visual = &visual;
  auto verifying = make_policy("entropy", "{question_vision: true, reference_rate: 0}");
  Rng rng(5);
  for (int i = 0; i < 50; ++i) {
    const QuestionChoice c = verifying->choose(s, rng);
    EXPECT_EQ(c.target, 2);
    EXPECT_EQ(c.concept_index, kColor);
  }
  EXPECT_GT(target_uncertainty(s, 2, kColor, true), 0.0);
  EXPECT_EQ(target_uncertainty(s, 2, kColor, false), 0.0);
  EXPECT_EQ(target_uncertainty(s, 1, kColor, true), 0.0);  // answered
  // Without the option the memory looks complete: uniform fallback, not always (2, color).
  auto plain = make_policy("entropy", "{reference_rate: 0}");
  std::set<int> targets;
  for (int i = 0; i < 200; ++i) targets.insert(plain->choose(s, rng).target);
  EXPECT_EQ(targets.size(), 4u);
}

TEST(EntropyContextPolicyTest, QuestionVisionMakesAVisionBeliefATarget) {
  Image image(four_boxes());
  VisualGraph visual;
  all_answered_but_one_vision_belief(image, visual, 1, kShape, 0, 0.8);
  RoundState s = image.state();
  s.visual = &visual;
  auto policy = make_policy("entropy_context", "{question_vision: true}");
  Rng rng(6);
  for (int i = 0; i < 50; ++i) {
    const QuestionChoice c = policy->choose(s, rng);
    EXPECT_EQ(c.target, 1);
    EXPECT_EQ(c.concept_index, kShape);
  }
}

TEST(EntropyPolicyTest, ReferenceRateOutsideTheUnitIntervalIsRefused) {
  for (const char* params : {"{reference_rate: -1}", "{reference_rate: 1.5}"}) {
    const std::string error = config_error("entropy", params);
    EXPECT_NE(error.find("params.reference_rate"), std::string::npos) << params << ": " << error;
    EXPECT_NE(error.find("must lie in [0, 1]"), std::string::npos) << error;
  }
  EXPECT_EQ(config_error("entropy", "{reference_rate: 0}"), "");
  EXPECT_EQ(config_error("entropy", "{reference_rate: 1}"), "");
}

// ---------------------------------------------------------------------------------------
// entropy_context: r_j = 1 - U_j, c_k = max_{j != k} r_j exp(-d_kj / d_max),
// P(k, a) ∝ (H / log n_a) (floor + c_k), reference j* = argmax (lowest index on ties) when
// c_k >= min_context, else none.

struct ContextByFormula {
  std::vector<double> c;  // c_k
  std::vector<int> best;  // j*_k
};

ContextByFormula context_by_formula(const Image& image) {
  const int n = image.objects();
  auto centre_distance = [&](int i, int j) {
    const Box &a = image.boxes[i], &b = image.boxes[j];
    return std::hypot(0.5 * (a.x1 + a.x2 - b.x1 - b.x2), 0.5 * (a.y1 + a.y2 - b.y1 - b.y2));
  };
  double d_max = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d_max = std::max(d_max, centre_distance(i, j));
  ContextByFormula out{std::vector<double>(n, -1.0), std::vector<int>(n, -1)};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j) {
      if (j == k) continue;
      const double r = 1.0 - static_cast<double>(image.unknown_concepts(j)) / image.concepts();
      const double v = r * std::exp(-centre_distance(k, j) / d_max);
      if (v > out.c[k]) out.c[k] = v, out.best[k] = j;  // strict: ties keep the lowest j
    }
  return out;
}

Expected context_expectation(const Image& image, const Histogram& h, double floor,
                             double min_context) {
  const ContextByFormula ctx = context_by_formula(image);
  const int objects = image.objects(), concepts = image.concepts();
  double total = 0.0;
  for (int k = 0; k < objects; ++k) total += image.unknown_concepts(k) * (floor + ctx.c[k]);
  Expected e(h);
  for (int k = 0; k < objects; ++k)
    for (int a = 0; a < concepts; ++a)
      if (!image.memory.is_one_hot(k, a))  // normalised entropy: 1 if unknown, 0 if known
        e.set(k, a, ctx.c[k] >= min_context ? ctx.best[k] : -1, (floor + ctx.c[k]) / total);
  return e;
}

// Pattern A: object 3 wholly known (r = 1), object 1 all but its shape (r = 3/4), object 0
// only its colour (r = 1/4), object 2 nothing (r = 0). Then
//   c_0 = max(0.75 a01 = 0.461, 1 a03 = 0.506) = 0.506, j* = 3 (reliability beats nearness)
//   c_1 = max(0.25 a01 = 0.154, 1 a13 = 0.733) = 0.733, j* = 3
//   c_2 = max(0.25 a02, 0.75 a12 = 0.377, 1 a23 = 0.685) = 0.685, j* = 3
void pattern_a(Image& image) {
  image.know_all(3);
  image.know(1, kSize, 1);
  image.know(1, kColor, 2);
  image.know(1, kMaterial, 0);
  image.know(0, kColor, 1);
}

TEST(EntropyContextPolicyTest, FormulaByHandForPatternA) {
  Image image(four_boxes());
  pattern_a(image);
  const ContextByFormula ctx = context_by_formula(image);
  EXPECT_NEAR(ctx.c[0], 0.5064, 1e-4);
  EXPECT_NEAR(ctx.c[1], 0.7334, 1e-4);
  EXPECT_NEAR(ctx.c[2], 0.6852, 1e-4);
  EXPECT_EQ(ctx.best, (std::vector<int>{3, 3, 3, 1}));
}

TEST(EntropyContextPolicyTest, DefaultMinContextGroundsOnlyAboveSevenTenths) {
  Image image(four_boxes());
  pattern_a(image);
  auto policy = make_policy("entropy_context");  // context_floor 0.05, min_context 0.7
  const Histogram h = sample(*policy, image, 200000, 31);
  const Expected e = context_expectation(image, h, 0.05, 0.7);
  // Only target 1 (c = 0.733) is grounded, on object 3; targets 0 (0.506) and 2 (0.685)
  // get zero-hop questions: a default of 0.2 would ground both.
  for (int a = 0; a < 4; ++a) {
    EXPECT_EQ(e.p[h.cell(0, a, -1)] > 0, a != kColor);
    EXPECT_EQ(e.p[h.cell(2, a, -1)] > 0, true);
  }
  EXPECT_GT(e.p[h.cell(1, kShape, 3)], 0.0);
  // Target weights: 3 x 0.556 : 1 x 0.783 : 4 x 0.735 for objects 0, 1, 2 - one weight per
  // object whatever n_a is (normalised entropy), so P(1, shape) = 0.783 / 5.393.
  EXPECT_NEAR(e.p[h.cell(1, kShape, 3)], 0.7834 / (3 * 0.5564 + 0.7834 + 4 * 0.7352), 1e-3);
  expect_frequencies(h, e);
}

TEST(EntropyContextPolicyTest, DefaultMinContextLiesBetween0695And0705) {
  // Objects on a row: 1 wholly known at x = 0, target 0 at x = d, 2 unknown at x = 1000
  // (d_max = 1000): c_0 = exp(-d / 1000), c_2 = exp(-1) = 0.368.
  for (const auto& [d, grounded] : {std::pair<double, bool>{349.6, true},      // c_0 = 0.7050
                                    std::pair<double, bool>{363.8, false}}) {  // c_0 = 0.6950
    SCOPED_TRACE("d = " + std::to_string(d));
    auto at = [](double x) { return Box{x - 10, 90, x + 10, 110}; };
    Image image({at(d), at(0), at(1000)});
    image.know_all(1);
    const ContextByFormula ctx = context_by_formula(image);
    EXPECT_NEAR(ctx.c[0], grounded ? 0.7050 : 0.6950, 1e-4);
    auto policy = make_policy("entropy_context");
    const Histogram h = sample(*policy, image, 20000, 36);
    const Expected e = context_expectation(image, h, 0.05, 0.7);
    EXPECT_EQ(e.p[h.cell(0, kColor, 1)] > 0, grounded);
    expect_frequencies(h, e);
  }
}

TEST(EntropyContextPolicyTest, ContextFloorIsTheWeightOfAnObjectWithoutReliableNeighbours) {
  // Object 3 knows all but its shape (r = 3/4); the others know nothing (r = 0). So c_3 = 0
  // and (3, shape) weighs only the floor, against 4 (floor + 0.75 a_k3) for objects 0, 1, 2:
  // P(3, shape) = 0.05 / 6.43 with the default floor, 0.5 / 8.23 with floor 0.5.
  for (const double floor : {0.05, 0.5}) {
    SCOPED_TRACE("context_floor " + std::to_string(floor));
    Image image(four_boxes());
    image.know(3, kSize, 1);
    image.know(3, kColor, 3);
    image.know(3, kMaterial, 1);
    auto policy = floor == 0.05 ? make_policy("entropy_context")
                                : make_policy("entropy_context", "{context_floor: 0.5}");
    const Histogram h = sample(*policy, image, 100000, 37);
    const Expected e = context_expectation(image, h, floor, 0.7);
    const double others = 4 * (3 * floor + 0.75 * (0.5064 + 0.7334 + 0.6852));
    EXPECT_NEAR(e.p[h.cell(3, kShape, -1)], floor / (floor + others), 1e-4);
    expect_frequencies(h, e);
  }
}

TEST(EntropyContextPolicyTest, ReferenceIsTheArgmaxOfReliabilityTimesAffinity) {
  struct Case {
    bool pattern_b;  // objects 1 and 3 wholly known, 0 and 2 nothing (else pattern A)
    double min_context;
    std::vector<int> reference;  // the reference each target must get (-1: none)
  };
  // Pattern B: c_0 = max(a01 = 0.615, a03 = 0.506), j* = 1 (the nearer of two reliable
  // objects); c_2 = max(a12 = 0.503, a23 = 0.685), j* = 3.
  const std::vector<Case> cases = {
      {false, 0.5, {3, 3, 3, -1}},
      {true, 0.6, {1, -1, 3, -1}},
      {true, 0.65, {-1, -1, 3, -1}},
      {true, 0.7, {-1, -1, -1, -1}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE("pattern " + std::string(c.pattern_b ? "B" : "A") + ", min_context " +
                 std::to_string(c.min_context));
    Image image(four_boxes());
    if (c.pattern_b) {
      image.know_all(1);
      image.know_all(3);
    } else {
      pattern_a(image);
    }
    auto policy =
        make_policy("entropy_context", "{min_context: " + std::to_string(c.min_context) + "}");
    const Histogram h = sample(*policy, image, 50000, 32);
    const Expected e = context_expectation(image, h, 0.05, c.min_context);
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 4; ++a)
        for (int j = -1; j < 4; ++j)
          if (h.counts[h.cell(k, a, j)] > 0) {
            EXPECT_EQ(j, c.reference[k]) << "target " << k;
          }
    expect_frequencies(h, e);
  }
}

TEST(EntropyContextPolicyTest, TiedReferencesGoToTheLowestIndex) {
  // Object 0 in the middle of a row, objects 1 and 2 wholly known at equal distances 100
  // (d_max = 200): c_0 = exp(-1/2) = 0.607 from both.
  Image image({Box{190, 90, 210, 110}, Box{90, 90, 110, 110}, Box{290, 90, 310, 110}});
  image.know_all(1);
  image.know_all(2);
  auto policy = make_policy("entropy_context", "{min_context: 0.6}");
  const Histogram h = sample(*policy, image, 4000, 33);
  Expected e(h);
  for (int a = 0; a < 4; ++a) e.set(0, a, 1, 0.25);
  expect_frequencies(h, e);
  // 0.607 is under the default bar: zero-hop questions.
  auto by_default = make_policy("entropy_context");
  const Histogram d = sample(*by_default, image, 4000, 34);
  Expected zero_hop(d);
  for (int a = 0; a < 4; ++a) zero_hop.set(0, a, -1, 0.25);
  expect_frequencies(d, zero_hop);
}

TEST(EntropyContextPolicyTest, ContextEqualToMinContextGrounds) {
  // All boxes at one place: d_max = 0, affinity 1, so c_0 = r_1 = 1 exactly: c_k >= 1 holds.
  Image image(std::vector<Box>(3, Box{100, 100, 140, 140}));
  image.know_all(1);
  image.know_all(2);
  auto policy = make_policy("entropy_context", "{min_context: 1}");
  const Histogram h = sample(*policy, image, 4000, 38);
  Expected e(h);
  for (int a = 0; a < 4; ++a) e.set(0, a, 1, 0.25);  // tie between 1 and 2: the lower
  expect_frequencies(h, e);
}

TEST(EntropyContextPolicyTest, NothingKnownIsEntropyWithZeroHopQuestions) {
  Image image(four_boxes());
  auto policy = make_policy("entropy_context");
  const Histogram h = sample(*policy, image, 80000, 35);
  Expected e(h);
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a) e.set(k, a, -1, 1.0 / 16);  // normalised: every entry alike
  expect_frequencies(h, e);
}

TEST(EntropyContextPolicyTest, BadParametersAreRefusedNamingTheKey) {
  for (const char* params : {"{min_context: 2}", "{min_context: -0.1}"}) {
    const std::string error = config_error("entropy_context", params);
    EXPECT_NE(error.find("params.min_context"), std::string::npos) << params << ": " << error;
    EXPECT_NE(error.find("must lie in [0, 1]"), std::string::npos) << error;
  }
  const std::string floor_error = config_error("entropy_context", "{context_floor: -1}");
  EXPECT_NE(floor_error.find("params.context_floor"), std::string::npos) << floor_error;
  EXPECT_NE(floor_error.find("must be >= 0"), std::string::npos) << floor_error;
  EXPECT_EQ(config_error("entropy_context", "{min_context: 1, context_floor: 0}"), "");
}

// ---------------------------------------------------------------------------------------
// belief_greedy: entries not one-hot by decreasing H, ties by (k, a); for each the zero-hop
// question, else one-hop with references ordered by (U_j, distance to k); the first whose
// program on the belief graph resolves to exactly k and that was not refused on this image;
// else the most uncertain entry, zero-hop. In the four-object image object 0 is the
// left-most, 1 the closest, 2 the right-most and 3 has no position word.

QuestionChoice choose(Policy& policy, Image& image) {
  Rng rng(41);
  return policy.choose(image.state(), rng);
}

// Plays the reply the engine would pass to observe().
void reply(Policy& policy, Image& image, const QuestionChoice& choice, ReplyKind kind) {
  const Question question = image.composer.compose(choice);
  Answer answer;
  answer.kind = kind;
  if (kind == ReplyKind::answer) {
    answer.value = "x";
    answer.concept_index = choice.concept_index;
    answer.state = 0;
  }
  RoundOutcome outcome;
  outcome.question = &question;
  outcome.answer = &answer;
  policy.observe(outcome);
}

TEST(BeliefGreedyPolicyTest, BlankMemoryAsksTheFirstMostUncertainEntryThatIsPlaced) {
  for (const char* reading : {"optimistic", "cautious"}) {
    Image image(four_boxes());
    auto policy = make_policy("belief_greedy", std::string("{reading: ") + reading + "}");
    policy->begin_image(4, 4);
    Rng rng(42), untouched(42);
    // Colour (log 6) first; of the four colour entries object 0 comes first and "the
    // left-most thing" is unique on the belief graph.
    EXPECT_EQ(policy->choose(image.state(), rng), (QuestionChoice{0, kColor, -1})) << reading;
    EXPECT_EQ(rng.next_u64(), untouched.next_u64()) << "belief_greedy never draws";
    EXPECT_EQ(image.composer.compose({0, kColor, -1}).position, Position::leftmost);
  }
}

TEST(BeliefGreedyPolicyTest, SkipsQuestionsRefusedOnThisImage) {
  Image image(four_boxes());
  auto policy = make_policy("belief_greedy");
  policy->begin_image(4, 4);
  const QuestionChoice left{0, kColor, -1}, closest{1, kColor, -1}, right{2, kColor, -1};
  ASSERT_EQ(choose(*policy, image), left);
  reply(*policy, image, left, ReplyKind::answer);  // a valid answer is no refusal
  EXPECT_EQ(choose(*policy, image), left);
  reply(*policy, image, left, ReplyKind::ambiguous_question);
  EXPECT_EQ(choose(*policy, image), closest);  // (0, colour) one-hop: no reference is unique
  reply(*policy, image, closest, ReplyKind::invalid_question);
  EXPECT_EQ(choose(*policy, image), right);
  reply(*policy, image, right, ReplyKind::ambiguous_question);
  // (3, colour) has no position word and no describable reference: next is shape (log 3).
  EXPECT_EQ(choose(*policy, image), (QuestionChoice{0, kShape, -1}));
  policy->begin_image(4, 4);  // a new image forgets the refusals
  EXPECT_EQ(choose(*policy, image), left);
}

// With skip_refused, a question the Oracle refused on this image is drawn again: with
// every question refused, no round repeats one while others are left (Entropy+Context,
// whose reference follows from the target, has 16 questions here: 10 rounds; Entropy 64:
// 30 rounds), and without it some do.
int repeats_when_everything_is_refused(const std::string& type, bool skip_refused, int rounds) {
  PluginPtr<Policy> p =
      make_policy(type, std::string("{skip_refused: ") + (skip_refused ? "true" : "false") + "}");
  Image image(four_boxes());  // 4 objects x 4 concepts x (zero-hop + 3 references)
  Rng rng(11);
  p->begin_image(image.objects(), image.concepts());
  Answer refusal;
  refusal.kind = ReplyKind::invalid_question;
  std::set<std::string> asked;
  int repeats = 0;
  for (int t = 1; t <= rounds; ++t) {
    RoundState s = image.state();
    s.round = t;
    const Question q = image.composer.compose(p->choose(s, rng));
    repeats += asked.insert(q.text).second ? 0 : 1;
    p->observe({&q, &refusal, 0.0, 0.0, t == rounds});
  }
  return repeats;
}

TEST(SkipRefusedTest, EntropyAndEntropyContextDrawARefusedQuestionAgain) {
  for (const auto& [type, rounds] :
       {std::pair<const char*, int>{"entropy", 30}, {"entropy_context", 10}}) {
    const int plain = repeats_when_everything_is_refused(type, false, rounds);
    const int skipping = repeats_when_everything_is_refused(type, true, rounds);
    EXPECT_EQ(skipping, 0) << type;
    EXPECT_GT(plain, 0) << type;
  }
}

TEST(BeliefGreedyPolicyTest, FallsBackToTheMostUncertainEntryZeroHop) {
  Image image(four_boxes());
  auto policy = make_policy("belief_greedy");
  policy->begin_image(4, 4);
  std::set<std::string> refused;
  QuestionChoice c;
  for (int i = 0; i < 100; ++i) {
    c = choose(*policy, image);
    const std::string text = image.composer.compose(c).text;
    if (!refused.insert(text).second) break;  // it asked a refused question: the fallback
    reply(*policy, image, c, ReplyKind::invalid_question);
  }
  // Objects 0, 1, 2 have a position word, so their 12 zero-hop questions resolve; nothing
  // else does on a blank belief graph. Then: the most uncertain entry, zero-hop.
  EXPECT_EQ(refused.size(), 12u);
  EXPECT_EQ(c, (QuestionChoice{0, kColor, -1}));
}

TEST(BeliefGreedyPolicyTest, EqualEntropiesAreTakenInObjectThenConceptOrder) {
  // Twelve objects in one box, the known colours all gray: no position word, no relation,
  // no unique description, so no question resolves and it asks the first most uncertain
  // entry. Colours of 0..4 are known, so the seven tied colour entries of objects 5..11
  // come first, in object order.
  Image image(std::vector<Box>(12, Box{100, 100, 140, 140}));
  for (int k = 0; k < 5; ++k) image.know(k, kColor, 0);
  auto policy = make_policy("belief_greedy");
  policy->begin_image(12, 4);
  EXPECT_EQ(choose(*policy, image), (QuestionChoice{5, kColor, -1}));
  for (int k = 5; k < 12; ++k) image.know(k, kColor, 0);  // then shape (log 3), object 0
  EXPECT_EQ(choose(*policy, image), (QuestionChoice{0, kShape, -1}));
}

// Colours of objects 0, 1, 2 known (all different), object 3 nothing: (3, colour) is the
// most uncertain entry. "the thing" is not unique; references by U (all 3/4), then distance
// to 3: object 1 (114, "the closest thing behind the blue thing"), 2 (139, "the closest
// thing left of the yellow thing"), 0 (250).
void colours_known(Image& image) {
  image.know(0, kColor, 0);  // gray
  image.know(1, kColor, 2);  // blue
  image.know(2, kColor, 4);  // yellow
}

TEST(BeliefGreedyPolicyTest, OptimisticTakesTheFirstOneHopReferenceInTheDocumentedOrder) {
  {
    Image image(four_boxes());
    colours_known(image);
    auto policy = make_policy("belief_greedy");  // optimistic by default
    policy->begin_image(4, 4);
    const QuestionChoice via_1{3, kColor, 1}, via_2{3, kColor, 2};
    EXPECT_EQ(choose(*policy, image), via_1) << "equal U: the nearer reference";
    EXPECT_TRUE(image.composer.compose(via_1).closest);
    reply(*policy, image, via_1, ReplyKind::ambiguous_question);
    EXPECT_EQ(choose(*policy, image), via_2) << "the next reference once the first is refused";
  }
  {
    Image image(four_boxes());
    colours_known(image);
    image.know(2, kSize, 1);  // U_2 = 1/2 < U_1 = 3/4: object 2 now comes first
    auto policy = make_policy("belief_greedy", "{reading: optimistic}");
    policy->begin_image(4, 4);
    EXPECT_EQ(choose(*policy, image), (QuestionChoice{3, kColor, 2})) << "lower U beats nearness";
  }
}

TEST(BeliefGreedyPolicyTest, CautiousReadingJudgesTheSameReferencesAmbiguous) {
  Image image(four_boxes());
  colours_known(image);
  auto policy = make_policy("belief_greedy", "{reading: cautious}");
  policy->begin_image(4, 4);
  // Object 3's colour is unknown, so "the blue thing" might be 1 or 3 (and so for every
  // reference): (3, colour) has no question; the next entries are the shapes (log 3), and
  // "the left-most gray thing" is unique.
  EXPECT_EQ(choose(*policy, image), (QuestionChoice{0, kShape, -1}));
}

TEST(BeliefGreedyPolicyTest, UnknownReadingIsRefusedNamingTheKey) {
  const std::string error = config_error("belief_greedy", "{reading: pessimistic}");
  EXPECT_NE(error.find("params.reading"), std::string::npos) << error;
  EXPECT_NE(error.find("'pessimistic'"), std::string::npos) << error;
}

}  // namespace
}  // namespace curio
