// SPDX-License-Identifier: MIT
// Unit under test: the learned policy (plugins/policies/learned): the full actor-critic loss
// gradient by finite differences, legal and reproducible choices, checkpoints.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <curio/learned/learned_net.hpp>
#include <curio/nn/sampling.hpp>
#include "support/fixtures.hpp"
#include "support/learned_plugin.hpp"
#include "support/nn_grad_check.hpp"

namespace curio::learned {
namespace {

using curio::testing::gradient_matches;
using curio::testing::random_matrix;

// A schema with C concepts of 2..5 states (names do not matter to the policy).
AttributeSchema schema_with(int concepts) {
  AttributeSchema s;
  s.name = "test";
  for (int a = 0; a < concepts; ++a) {
    Concept c;
    c.name = "c" + std::to_string(a);
    for (int l = 0; l < 2 + a; ++l) c.states.push_back("s" + std::to_string(l));
    s.concepts.push_back(c);
  }
  s.noun = concepts - 1;
  return s;
}

std::vector<Box> random_boxes(Rng& rng, int k, double w = 480, double h = 320) {
  std::vector<Box> boxes;
  for (int i = 0; i < k; ++i) {
    const double x = rng.uniform(0, 0.9 * w), y = rng.uniform(0, 0.9 * h);
    boxes.push_back({x, y, x + rng.uniform(0.02, 0.1) * w, y + rng.uniform(0.02, 0.1) * h});
  }
  return boxes;
}

// Every declared parameter at its default, then `overrides` (name -> YAML text).
PluginConfig config_for(const Policy& p, uint64_t seed,
                        const std::vector<std::pair<std::string, std::string>>& overrides = {}) {
  PluginConfig c;
  c.plugin_name = "learned";
  c.seed = seed;
  for (const ParamSpec& s : p.param_specs()) {
    // The tests start untrained unless they load a checkpoint.
    std::string text = s.name == "random_init" ? "true" : s.default_value;
    for (const auto& [k, v] : overrides)
      if (k == s.name) text = v;
    ParamValue v;
    v.type = s.type;
    v.text = text;
    v.where = "test";
    if (s.type == ParamType::boolean) v.boolean = text == "true";
    if (s.type == ParamType::integer) v.integer = std::stoll(text), v.number = v.integer;
    if (s.type == ParamType::number) v.number = std::stod(text);
    c.values[s.name] = v;
  }
  return c;
}

// ---------------------------------------------------------------------------------------
// Finite differences of the whole A2C loss of one dialog.

struct Dialog {
  Matrix boxes, centres, from_vision;
  SpatialFacts facts;
  std::vector<Matrix> entropy;
  std::vector<RoundInput> inputs;
  std::vector<RoundAction> actions;
  std::vector<double> rewards;
};

// Plays `rounds` rounds on K objects x C concepts with sampled actions and random rewards;
// round inputs follow the actions (last target/reference, random validity).
Dialog play(PolicyNetwork& net, Rng& rng, int k, int c, int rounds, double known_share) {
  Dialog d;
  d.boxes.resize(k, 4);
  d.centres.resize(k, 2);
  const std::vector<Box> bs = random_boxes(rng, k, 1, 1);
  for (int i = 0; i < k; ++i) {
    d.boxes.row(i) << bs[i].x1, bs[i].y1, bs[i].x2, bs[i].y2;
    d.centres.row(i) << bs[i].center_x(), bs[i].center_y();
  }
  spatial_facts(bs, 1, 1, d.facts);
  // A few more L edges than random boxes give, so that the channel varies.
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      if (i != j && rng.uniform() < 0.3) d.facts.closest(i, j) = 1.0;
  d.entropy.resize(rounds);
  d.from_vision = Matrix::Zero(k, c);
  for (auto& e : d.entropy) {
    e.resize(k, c);
    for (int q = 0; q < e.size(); ++q)
      e.data()[q] = rng.uniform() < known_share ? 0.0 : rng.uniform(0.2, 1.0);
  }
  // Some known entries of the first round came from the visual system.
  for (int q = 0; q < d.from_vision.size(); ++q)
    if (d.entropy[0].data()[q] == 0.0 && rng.uniform() < 0.5) d.from_vision.data()[q] = 1.0;
  net.begin_image(d.boxes, d.centres, c, true, rounds, &d.facts);
  RoundInput in{nullptr, -1, -1, false, &d.from_vision};
  for (int t = 0; t < rounds; ++t) {
    in.entropy = &d.entropy[t];
    d.inputs.push_back(in);
    RoundOutputs& r = net.forward_target(in);
    RoundAction a;
    a.slot = nn::sample_categorical(r.pi, rng);
    if (k > 1) {
      net.forward_reference(a.slot);
      a.use_reference = t % 2 == 0;  // both kinds of round
      if (a.use_reference)
        a.reference =
            PolicyNetwork::candidate_object(nn::sample_categorical(r.rho, rng), a.slot / c);
    }
    r.action = a;
    r.reward = rng.uniform(-0.2, 1.0);
    d.actions.push_back(a);
    d.rewards.push_back(r.reward);
    in.last_target_slot = a.slot;
    in.last_reference = a.reference;
    in.last_valid = rng.uniform() < 0.5;
  }
  return d;
}

// Replays the same inputs and actions at the current parameters.
void replay(PolicyNetwork& net, const Dialog& d, int c) {
  net.begin_image(d.boxes, d.centres, c, true, static_cast<int>(d.inputs.size()), &d.facts);
  for (size_t t = 0; t < d.inputs.size(); ++t) {
    RoundOutputs& r = net.forward_target(d.inputs[t]);
    if (d.boxes.rows() > 1) net.forward_reference(d.actions[t].slot);
    r.action = d.actions[t];
    r.reward = d.rewards[t];
  }
}

// Seeds are picked so that no ReLU or max-pool sits within the step h of a kink (there the
// central difference straddles two slopes: seen as errors that shrink with h).
void check_full_gradient(int k, int c, int rounds, Mask mask, uint64_t seed, bool spatial = true,
                         bool source = false, Architecture arch = Architecture::kCurio,
                         bool self_weight = false) {
  NetConfig cfg;
  cfg.architecture = arch;
  cfg.self_weight = self_weight;
  cfg.concepts = c;
  cfg.hidden = 8;  // 2 units per slot: small enough for finite differences of every weight
  cfg.target_width = 6;
  cfg.reference_width = 8;
  cfg.mask = mask;
  cfg.spatial_inputs = spatial;
  cfg.source_input = source;
  const std::unique_ptr<PolicyNetwork> owned = make_network(cfg);
  PolicyNetwork& net = *owned;
  Rng rng(seed);
  net.init(rng);
  const Dialog d = play(net, rng, k, c, rounds, 0.3);
  LossOptions o;
  o.gamma = 0.9;
  o.entropy_weight = 0.05;
  o.value_weight = 0.7;
  o.epsilon = 0.1;
  // The advantages are detached in A2C: hold them at their values at these parameters.
  const Advantages adv = net.advantages(o.gamma);
  net.parameters().zero_grad();
  const double scale = 0.37;
  net.finish_image(o, true, scale, &adv);
  auto loss = [&] {
    replay(net, d, c);
    return scale * net.finish_image(o, false, 1.0, &adv).total;
  };
  for (nn::Parameter* p : net.parameters()) {
    const Matrix analytic = p->grad;
    if (analytic.cwiseAbs().maxCoeff() < 1e-12) {
      // Exactly zero in theory, e.g. the bias of a softmax's score layer (softmax ignores a
      // shift): the loss must not move either.
      const double saved = p->value(0, 0);
      const double l0 = loss();
      p->value(0, 0) = saved + 1e-3;
      EXPECT_NEAR(loss(), l0, 1e-9) << p->name;
      p->value(0, 0) = saved;
      continue;
    }
    EXPECT_TRUE(gradient_matches(p->name, p->value, analytic, loss, 1e-5, 1e-5));
  }
  // The check must have checked something in every part of the network.
  const bool paper = arch == Architecture::kPaper;
  std::vector<const char*> parts = {"loc.0.weight", "lstm.weight", "target.head.1.weight",
                                    "target.value.1.weight"};
  if (paper) {
    parts.insert(parts.end(), {"target.conv1.weight", "target.conv2.weight"});
  } else {
    parts.insert(parts.end(), {"target.conv1.self.weight", "target.conv1.nb.weight"});
  }
  if (k > 1) {
    parts.insert(parts.end(),
                 {"reference.head.1.weight", "use.head.1.weight", "reference.value.1.weight"});
    if (paper) {
      parts.insert(parts.end(), {"reference.conv1.weight", "reference.conv2.weight",
                                 "use.conv1.weight", "use.conv2.weight"});
    } else {
      parts.insert(parts.end(), {"reference.conv1.self.weight", "reference.conv2.nb.weight",
                                 "use.conv1.nb.weight"});
    }
  }
  if (paper && self_weight) {
    parts.insert(parts.end(), {"target.conv1.self.weight", "target.conv2.self.weight"});
    if (k > 1) parts.insert(parts.end(), {"reference.conv1.self.weight", "use.conv2.self.weight"});
  }
  for (const char* name : parts) {
    ASSERT_NE(net.parameters().find(name), nullptr) << name;
    EXPECT_GT(net.parameters().find(name)->grad.cwiseAbs().maxCoeff(), 0.0) << name;
  }
}

TEST(LearnedNet, FullLossGradientMatchesFiniteDifferences) {
  check_full_gradient(4, 3, 5, Mask::kNone, 11);
}

TEST(LearnedNet, FullLossGradientWithMaskAndFourConcepts) {
  check_full_gradient(3, 4, 4, Mask::kAll, 12);
}

TEST(LearnedNet, FullLossGradientForOneObject) { check_full_gradient(1, 3, 3, Mask::kNone, 13); }

TEST(LearnedNet, FullLossGradientWithTheSourceChannel) {
  check_full_gradient(4, 4, 4, Mask::kAnswered, 16, true, true);
}

TEST(LearnedNet, FullLossGradientWithThePapersChannelsOnly) {
  check_full_gradient(5, 4, 4, Mask::kNone, 15, false);
}

// The paper's appendix network (architecture: paper): the same loss, its own backward pass.
TEST(PaperNet, FullLossGradientMatchesFiniteDifferences) {
  check_full_gradient(4, 4, 5, Mask::kNone, 21, false, false, Architecture::kPaper);
}

TEST(PaperNet, FullLossGradientWithMaskAndThreeConcepts) {
  check_full_gradient(5, 3, 4, Mask::kAll, 22, false, false, Architecture::kPaper);
}

TEST(PaperNet, FullLossGradientForOneObject) {
  check_full_gradient(1, 4, 3, Mask::kNone, 23, false, false, Architecture::kPaper);
}

TEST(PaperNet, FullLossGradientWithSpatialAndSourceChannels) {
  check_full_gradient(4, 4, 4, Mask::kAnswered, 24, true, true, Architecture::kPaper);
}

TEST(PaperNet, FullLossGradientWithSelfWeights) {
  check_full_gradient(4, 4, 4, Mask::kNone, 25, false, false, Architecture::kPaper, true);
  check_full_gradient(1, 3, 3, Mask::kAll, 26, true, false, Architecture::kPaper, true);
}

TEST(PaperNet, HasThePapersShapes) {
  NetConfig cfg;
  cfg.architecture = Architecture::kPaper;
  cfg.spatial_inputs = false;
  const std::unique_ptr<PolicyNetwork> net = make_network(cfg);
  const nn::ParameterSet& p = net->parameters();
  // LSTM 32 -> 64 (the gate product is [x, h] -> 4 x 64), GCNs without bias.
  EXPECT_EQ(p.find("lstm.weight")->value.size(), (32 + 64) * 4 * 64);
  EXPECT_EQ(p.find("target.conv1.weight")->value.rows(), 16);
  EXPECT_EQ(p.find("target.conv1.weight")->value.cols(), 16);
  EXPECT_EQ(p.find("reference.conv1.weight")->value.cols(), 128);
  EXPECT_EQ(p.find("reference.conv1.weight")->value.rows(), 64);
  EXPECT_EQ(p.find("use.conv2.weight")->value.rows(), 64);
  EXPECT_EQ(p.find("target.conv1.bias"), nullptr);
  // The PyTorch reference model (57,123 parameters) has the same layers; its LSTMCell keeps
  // two bias vectors (b_ih + b_hh, 256 each) where one does the same.
  Eigen::Index values = 0;
  for (const nn::Parameter* q : p) values += q->value.size();
  EXPECT_EQ(values, 57123 - 256);
  Rng rng(1);
  net->init(rng);
  const Matrix boxes = random_matrix(rng, 5, 4).cwiseAbs();
  EXPECT_THROW(net->begin_image(boxes, random_matrix(rng, 5, 2), 3, false, 4), Error);
}

TEST(LearnedNet, SoftmaxIsADistributionAndMasksKnownSlots) {
  NetConfig cfg;
  cfg.mask = Mask::kAll;
  CurioNet net(cfg);
  Rng rng(3);
  net.init(rng);
  const Matrix boxes = random_matrix(rng, 6, 4).cwiseAbs();
  const Matrix centres = random_matrix(rng, 6, 2);
  Matrix entropy = Matrix::Constant(6, 4, 0.5);
  entropy(2, 1) = entropy(0, 0) = 0.0;
  SpatialFacts facts;
  facts.extreme = Vector::Zero(6);
  facts.closest = Matrix::Zero(6, 6);
  net.begin_image(boxes, centres, 4, false, 10, &facts);
  RoundInput in{&entropy, -1, -1, false, nullptr};
  for (int t = 0; t < 5; ++t) {
    const RoundOutputs& r = net.forward_target(in);
    EXPECT_NEAR(r.pi.sum(), 1.0, 1e-12);
    EXPECT_EQ(r.pi(0), 0.0);
    EXPECT_EQ(r.pi(2 * 4 + 1), 0.0);
    EXPECT_EQ(r.num_choosable, 22);
    const RoundOutputs& rr = net.forward_reference(5);
    EXPECT_EQ(rr.rho.size(), 5);
    EXPECT_NEAR(rr.rho.sum(), 1.0, 1e-12);
    EXPECT_GT(rr.p_use, 0.0);
    EXPECT_LT(rr.p_use, 1.0);
  }
}

// ---------------------------------------------------------------------------------------
// The Policy interface.

struct Played {
  std::vector<QuestionChoice> choices;
};

// Plays `images` images of random K in 1..10 with C concepts through `p`; memory entries
// become one-hot as if every answer were valid, so that masks and entropies change.
Played play_episode(LearnedPolicy& p, uint64_t seed, bool training, int images, int concepts,
                    int rounds = 12, bool check_legal = true, bool defer = false) {
  Played out;
  Rng env(seed);
  Rng rng(seed + 1);
  const AttributeSchema schema = schema_with(concepts);
  p.begin_episode({images, training, seed, defer});
  for (int i = 0; i < images; ++i) {
    const int k = 1 + env.below(10);
    const std::vector<Box> boxes = random_boxes(env, k);
    GraphMemory m(schema, k);
    for (int q = 0; q < k * concepts; ++q)
      if (env.uniform() < 0.3) m.apply_answer(q / concepts, q % concepts, 0);
    p.begin_image(k, concepts);
    Question question;
    Answer answer;
    for (int t = 1; t <= rounds; ++t) {
      const RoundState s = testing::round_state(m, boxes, t, rounds);
      const QuestionChoice c = p.choose(s, rng);
      if (check_legal) {
        EXPECT_GE(c.target, 0);
        EXPECT_LT(c.target, k);
        EXPECT_GE(c.concept_index, 0);
        EXPECT_LT(c.concept_index, concepts);
        EXPECT_GE(c.reference, -1);
        EXPECT_LT(c.reference, k);
        EXPECT_NE(c.reference, c.target);
      }
      out.choices.push_back(c);
      const bool valid = env.uniform() < 0.5;
      answer.kind = valid ? ReplyKind::answer : ReplyKind::ambiguous_question;
      double reward = 0.0;
      if (valid && !m.is_one_hot(c.target, c.concept_index)) {
        m.apply_answer(c.target, c.concept_index, 0);
        reward = 1.0 / (k * concepts);
      }
      question.choice = c;
      RoundOutcome o;
      o.question = &question;
      o.answer = &answer;
      o.reward = reward;
      o.dialog_over = t == rounds || m.all_one_hot();
      p.observe(o);
      if (o.dialog_over) break;
    }
  }
  p.end_episode();
  return out;
}

TEST(LearnedPolicy, ChoicesAreAlwaysLegal) {
  for (int concepts : {3, 4}) {
    for (bool training : {true, false}) {
      LearnedPolicy p;
      p.configure(config_for(p, 7));
      play_episode(p, 100 + concepts, training, 25, concepts);
      EXPECT_EQ(p.updates(), training ? 1 : 0);
    }
  }
}

TEST(LearnedPolicy, AnyConceptCountWorksWithOneNetwork) {
  // Trained (one update) on 4 concepts, then acting on 3 and 5: shared weights, no error.
  LearnedPolicy p;
  p.configure(config_for(p, 8));
  play_episode(p, 1, true, 5, 4);
  play_episode(p, 2, false, 5, 3);
  play_episode(p, 3, false, 5, 5);
}

TEST(LearnedPolicy, MaskKnownNeverTargetsAKnownEntry) {
  LearnedPolicy p;
  p.configure(config_for(p, 9, {{"mask", "all"}}));
  for (bool training : {true, false}) {
    const AttributeSchema schema = schema_with(4);
    Rng env(5), rng(6);
    p.begin_episode({1, training, 0});
    for (int trial = 0; trial < 30; ++trial) {
      const int k = 2 + env.below(8);
      const std::vector<Box> boxes = random_boxes(env, k);
      GraphMemory m(schema, k);
      for (int q = 0; q < k * 4 - 1; ++q)
        if (env.uniform() < 0.8) m.apply_answer(q / 4, q % 4, 1);
      p.begin_image(k, 4);
      const RoundState s = testing::round_state(m, boxes);
      const QuestionChoice c = p.choose(s, rng);
      EXPECT_FALSE(m.is_one_hot(c.target, c.concept_index));
      Answer a;
      Question q;
      p.observe({&q, &a, 0.0, 0.0, true});
    }
    p.end_episode();
  }
}

TEST(LearnedPolicy, MaskAnsweredKeepsVisionBeliefsChoosable) {
  LearnedPolicy p;
  p.configure(config_for(p, 10, {{"mask", "answered"}, {"source_input", "true"}}));
  const AttributeSchema schema = schema_with(4);
  Rng env(7), rng(8);
  int vision_targets = 0;
  p.begin_episode({1, true, 0});
  for (int trial = 0; trial < 60; ++trial) {
    const int k = 2 + env.below(8);
    const std::vector<Box> boxes = random_boxes(env, k);
    GraphMemory m(schema, k);
    // Most entries one-hot: half from answers, half from the visual system; one unknown.
    for (int q = 1; q < k * 4; ++q)
      m.set_one_hot(q / 4, q % 4, 1,
                    env.uniform() < 0.5 ? BeliefSource::top_down : BeliefSource::bottom_up);
    p.begin_image(k, 4);
    const RoundState s = testing::round_state(m, boxes, 1, 1);
    const QuestionChoice c = p.choose(s, rng);
    EXPECT_NE(m.source(c.target, c.concept_index), BeliefSource::top_down);
    vision_targets += m.source(c.target, c.concept_index) == BeliefSource::bottom_up;
    Answer a;
    Question q;
    p.observe({&q, &a, 0.0, 0.0, true});
  }
  p.end_episode();
  EXPECT_GT(vision_targets, 0) << "beliefs from the visual system were never asked about";
}

TEST(LearnedPolicy, DeterministicUnderASeed) {
  LearnedPolicy a, b, c;
  a.configure(config_for(a, 21));
  b.configure(config_for(b, 21));
  c.configure(config_for(c, 22));
  const Played pa = play_episode(a, 5, true, 10, 4);
  const Played pb = play_episode(b, 5, true, 10, 4);
  EXPECT_EQ(pa.choices, pb.choices);
  EXPECT_EQ(a.save_state(), b.save_state());
  // Another initialisation seed gives another network.
  EXPECT_NE(a.save_state(), c.save_state());
  // Training changed the weights, and identically.
  const Played qa = play_episode(a, 6, true, 10, 4);
  const Played qb = play_episode(b, 6, true, 10, 4);
  EXPECT_EQ(qa.choices, qb.choices);
  EXPECT_EQ(a.save_state(), b.save_state());
}

TEST(LearnedPolicy, GreedyPlayIgnoresTheRng) {
  LearnedPolicy p;
  p.configure(config_for(p, 4));
  // Same environment, different policy Rng streams: play_episode derives rng from seed + 1,
  // so drive two environments that share the layout but not the Rng.
  const AttributeSchema schema = schema_with(4);
  Rng env(77);
  const int k = 7;
  const std::vector<Box> boxes = random_boxes(env, k);
  std::vector<std::vector<QuestionChoice>> runs;
  for (uint64_t stream : {1u, 2u, 3u}) {
    Rng rng(stream);
    GraphMemory m(schema, k);
    p.begin_episode({1, false, stream});
    p.begin_image(k, 4);
    std::vector<QuestionChoice> choices;
    Answer answer;
    Question question;
    for (int t = 1; t <= 10; ++t) {
      const RoundState s = testing::round_state(m, boxes, t, 10);
      choices.push_back(p.choose(s, rng));
      answer.kind = t % 3 ? ReplyKind::answer : ReplyKind::invalid_question;
      if (answer.valid()) m.apply_answer(choices.back().target, choices.back().concept_index, 0);
      p.observe({&question, &answer, 0.0, 0.0, t == 10});
    }
    p.end_episode();
    runs.push_back(choices);
  }
  EXPECT_EQ(runs[0], runs[1]);
  EXPECT_EQ(runs[0], runs[2]);
  // The dialog moved on: not ten times the same question.
  std::vector<QuestionChoice> distinct;
  for (const auto& c : runs[0])
    if (std::find(distinct.begin(), distinct.end(), c) == distinct.end()) distinct.push_back(c);
  EXPECT_GT(distinct.size(), 1u);
}

// Words a choice as its three numbers: two choices get one text only when they are equal,
// as the engine's composer words one choice on one memory.
class NumberComposer final : public QuestionComposer {
 public:
  const Question& compose(const QuestionChoice& c) override {
    q_.choice = c;
    q_.text = std::to_string(c.target) + "/" + std::to_string(c.concept_index) + "/" +
              std::to_string(c.reference);
    return q_;
  }

 private:
  Question q_;
};

// Greedy play where the Oracle refuses every question and the memory never changes.
std::vector<std::string> refused_dialog(bool skip_refused, int objects, int rounds) {
  LearnedPolicy p;
  p.configure(config_for(p, 5, {{"skip_refused", skip_refused ? "true" : "false"}}));
  const AttributeSchema schema = schema_with(4);
  Rng env(3);
  const std::vector<Box> boxes = random_boxes(env, objects);
  GraphMemory m(schema, objects);
  NumberComposer composer;
  Rng rng(1);
  p.begin_episode({1, false, 1});
  p.begin_image(objects, 4);
  std::vector<std::string> asked;
  Answer refusal;
  refusal.kind = ReplyKind::ambiguous_question;
  for (int t = 1; t <= rounds; ++t) {
    RoundState s = testing::round_state(m, boxes, t, rounds);
    s.composer = &composer;
    const Question q = composer.compose(p.choose(s, rng));
    asked.push_back(q.text);
    p.observe({&q, &refusal, 0.0, 0.0, t == rounds});
  }
  p.end_episode();
  return asked;
}

TEST(LearnedPolicy, SkipRefusedNeverRepeatsARefusedQuestionUntilAllAre) {
  // 2 objects x 4 concepts, each zero-hop or about the other object: 16 questions.
  const std::vector<std::string> skipping = refused_dialog(true, 2, 20);
  const std::vector<std::string> plain = refused_dialog(false, 2, 20);
  EXPECT_EQ(skipping[0], plain[0]);  // nothing refused yet: the plain greedy choice
  std::vector<std::string> first(skipping.begin(), skipping.begin() + 16);
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::unique(first.begin(), first.end()), first.end()) << "a refused question came back";
  // All 16 refused: it falls back to the plain greedy choice and plays on.
  for (size_t t = 16; t < skipping.size(); ++t)
    EXPECT_TRUE(std::binary_search(first.begin(), first.end(), skipping[t])) << skipping[t];
  // Without it the greedy network asks some refused question again within 16 rounds.
  std::vector<std::string> p16(plain.begin(), plain.begin() + 16);
  std::sort(p16.begin(), p16.end());
  EXPECT_NE(std::unique(p16.begin(), p16.end()), p16.end());
}

// verify_below: with one entry unknown and rounds to spare, greedy play asks about the visual
// system's one-hot beliefs below the confidence, least confident first and each once, and
// the unknown entry when only its round is left; answered entries are never asked.
TEST(LearnedPolicy, VerifyBelowAsksTheLeastConfidentVisionBeliefsFirst) {
  const AttributeSchema schema = schema_with(4);
  const int k = 3;
  Rng env(5);
  const std::vector<Box> boxes = random_boxes(env, k);
  GraphMemory m(schema, k);
  VisualGraph visual(schema, k);
  // Slot 0 unknown; odd slots answered; even slots from f_v, confidence falling with q.
  for (int q = 1; q < k * 4; ++q) {
    const int o = q / 4, a = q % 4;
    m.set_one_hot(o, a, 0, q % 2 ? BeliefSource::top_down : BeliefSource::bottom_up);
    Eigen::MatrixXd& p = visual.concept_matrix(a);
    p.row(o).setConstant(0.0);
    const double confidence = 1.0 - 0.005 * q;  // slot 10 is the least confident
    p(o, 0) = confidence;
    p(o, 1) = 1.0 - confidence;
  }
  auto dialog = [&](const std::string& below, int budget) {
    LearnedPolicy p;
    p.configure(config_for(p, 5, {{"verify_below", below}}));
    NumberComposer composer;
    Rng rng(1);
    p.begin_episode({1, false, 1});
    p.begin_image(k, 4);
    std::vector<int> slots;
    Answer refusal;
    refusal.kind = ReplyKind::ambiguous_question;
    for (int t = 1; t <= budget; ++t) {
      RoundState s = testing::round_state(m, boxes, t, budget);
      s.composer = &composer;
      s.visual = &visual;
      const QuestionChoice c = p.choose(s, rng);
      slots.push_back(c.target * 4 + c.concept_index);
      const Question& q = composer.compose(c);
      p.observe({&q, &refusal, 0.0, 0.0, t == budget});
    }
    p.end_episode();
    return slots;
  };
  // Every f_v belief (slots 10, 8, 6, 4, 2 by confidence), then the unknown one.
  EXPECT_EQ(dialog("1", 7), (std::vector<int>{10, 8, 6, 4, 2, 0, 0}));
  // Only those below 0.965 (slots 10 and 8), and the last round is the unknown entry's.
  EXPECT_EQ(dialog("0.965", 3), (std::vector<int>{10, 8, 0}));
  EXPECT_EQ(dialog("1", 2), (std::vector<int>{10, 0}));
  // Off: the network's own choice, the only entry its mask leaves.
  EXPECT_EQ(dialog("0", 2), (std::vector<int>{0, 0}));
}

TEST(LearnedPolicy, SaveLoadRoundTrip) {
  LearnedPolicy a;
  a.configure(config_for(a, 31));
  play_episode(a, 9, true, 8, 4);
  play_episode(a, 10, true, 8, 4);
  const std::string bytes = a.save_state();
  LearnedPolicy b;
  b.configure(config_for(b, 99));  // another init, then overwritten
  EXPECT_NE(b.save_state(), bytes);
  b.load_state(bytes);
  EXPECT_EQ(b.save_state(), bytes);
  EXPECT_EQ(b.updates(), 2);
  // Same greedy play, and the same next update (Adam moments came along).
  EXPECT_EQ(play_episode(a, 11, false, 6, 4).choices, play_episode(b, 11, false, 6, 4).choices);
  play_episode(a, 12, true, 6, 4);
  play_episode(b, 12, true, 6, 4);
  EXPECT_EQ(a.save_state(), b.save_state());
}

TEST(LearnedPolicy, RejectsBadCheckpoints) {
  LearnedPolicy a;
  a.configure(config_for(a, 1));
  const std::string good = a.save_state();
  const std::string before = a.save_state();
  std::string corrupt = good;
  corrupt[corrupt.size() / 2] ^= 0x20;
  EXPECT_THROW(a.load_state(corrupt), Error);
  EXPECT_THROW(a.load_state(good.substr(0, good.size() - 9)), Error);
  EXPECT_THROW(a.load_state("not a checkpoint"), Error);
  EXPECT_EQ(a.save_state(), before);  // nothing changed
  LearnedPolicy wide;
  wide.configure(config_for(wide, 1, {{"hidden", "32"}}));
  try {
    wide.load_state(good);
    FAIL() << "a hidden-64 checkpoint loaded into a hidden-32 network";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hidden 64"), std::string::npos) << e.what();
  }
}

// Batch training: a deferred episode leaves the weights alone and hands over its gradient;
// a batch of one applied later is exactly the step the episode would have taken itself.
TEST(LearnedPolicy, ADeferredBatchOfOneIsTheDirectStep) {
  for (const char* arch : {"curio", "paper"}) {
    const std::vector<std::pair<std::string, std::string>> params = {{"architecture", arch},
                                                                     {"spatial_inputs", "false"}};
    LearnedPolicy direct, deferred;
    direct.configure(config_for(direct, 41, params));
    deferred.configure(config_for(deferred, 41, params));
    ASSERT_TRUE(deferred.traits().batch_trainable);
    const std::string start = deferred.save_state();
    const Played a = play_episode(direct, 7, true, 6, 4);
    const Played b = play_episode(deferred, 7, true, 6, 4, 12, true, true);
    EXPECT_EQ(a.choices, b.choices) << arch;
    EXPECT_EQ(deferred.save_state(), start) << arch << ": a deferred episode changed the weights";
    const std::string update = deferred.take_update();
    ASSERT_FALSE(update.empty());
    EXPECT_TRUE(deferred.take_update().empty()) << "an update is handed over once";
    deferred.apply_updates({update});
    EXPECT_EQ(deferred.save_state(), direct.save_state()) << arch;
    EXPECT_EQ(deferred.training_stats(), direct.training_stats()) << arch;
  }
}

// The batch's step depends on the updates and their order only, not on which instance
// computed them: the property that makes threads and MPI ranks interchangeable.
TEST(LearnedPolicy, ABatchStepDependsOnlyOnItsUpdates) {
  LearnedPolicy master, x, y, z;
  for (LearnedPolicy* p : {&master, &x, &y, &z}) p->configure(config_for(*p, 43));
  const std::string start = master.save_state();
  play_episode(x, 1, true, 5, 4, 12, true, true);
  play_episode(y, 2, true, 5, 4, 12, true, true);
  const std::string u1 = x.take_update(), u2 = y.take_update();
  play_episode(z, 1, true, 5, 4, 12, true, true);
  const std::string v1 = z.take_update();
  z.load_state(start);
  play_episode(z, 2, true, 5, 4, 12, true, true);
  const std::string v2 = z.take_update();
  EXPECT_EQ(u1, v1);
  EXPECT_EQ(u2, v2);
  master.apply_updates({u1, u2});
  EXPECT_NE(master.save_state(), start);
  LearnedPolicy again;
  again.configure(config_for(again, 43));
  again.apply_updates({v1, v2});
  EXPECT_EQ(again.save_state(), master.save_state());
  // An update from another network is refused, and changes nothing.
  LearnedPolicy other;
  other.configure(config_for(other, 43, {{"hidden", "32"}}));
  const std::string before = other.save_state();
  EXPECT_THROW(other.apply_updates({u1}), Error);
  EXPECT_THROW(other.apply_updates({"garbage"}), Error);
  EXPECT_EQ(other.save_state(), before);
}

TEST(LearnedPolicy, PaperArchitectureTrainsSavesAndLoads) {
  const std::vector<std::pair<std::string, std::string>> paper = {{"architecture", "paper"},
                                                                  {"spatial_inputs", "false"}};
  LearnedPolicy a;
  a.configure(config_for(a, 31, paper));
  const std::string untrained = a.save_state();
  play_episode(a, 9, true, 8, 4);
  EXPECT_NE(a.save_state(), untrained);  // one update moved the weights
  const std::string bytes = a.save_state();
  LearnedPolicy b;
  b.configure(config_for(b, 99, paper));
  b.load_state(bytes);
  EXPECT_EQ(b.save_state(), bytes);
  EXPECT_EQ(play_episode(a, 11, false, 6, 4).choices, play_episode(b, 11, false, 6, 4).choices);
  // The other architecture refuses it, naming the one to set.
  LearnedPolicy curio;
  curio.configure(config_for(curio, 1, {{"spatial_inputs", "false"}}));
  try {
    curio.load_state(bytes);
    FAIL() << "a paper checkpoint loaded into the curio network";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("architecture to paper"), std::string::npos) << e.what();
  }
  // Built for 4 concepts: a 3-concept schema is refused with the fix.
  LearnedPolicy c;
  c.configure(config_for(c, 1, paper));
  EXPECT_THROW(play_episode(c, 1, false, 1, 3), Error);
  LearnedPolicy three;
  three.configure(config_for(three, 1, {{"architecture", "paper"}, {"concepts", "3"}}));
  play_episode(three, 1, true, 2, 3);
  EXPECT_THROW(three.configure(config_for(three, 1, {{"architecture", "papers"}})), Error);
}

TEST(LearnedPolicy, RejectsBadParameters) {
  LearnedPolicy p;
  EXPECT_THROW(p.configure(config_for(p, 1, {{"hidden", "30"}})), ConfigError);
  EXPECT_THROW(p.configure(config_for(p, 1, {{"epsilon", "1.5"}})), ConfigError);
  EXPECT_THROW(p.configure(config_for(p, 1, {{"reward", "points"}})), ConfigError);
  EXPECT_THROW(p.configure(config_for(p, 1, {{"verify_below", "1.5"}})), ConfigError);
  EXPECT_THROW(p.configure(config_for(p, 1, {{"checkpoint", "/nonexistent/x.ckpt"}})), ConfigError);
  EXPECT_TRUE(p.traits().trainable);
  EXPECT_TRUE(p.traits().asks_one_hop);
}

TEST(LearnedPolicy, TrainingStatsAfterAnUpdate) {
  LearnedPolicy p;
  p.configure(config_for(p, 2));
  EXPECT_TRUE(p.training_stats().empty());
  play_episode(p, 3, true, 6, 4);
  const auto stats = p.training_stats();
  ASSERT_FALSE(stats.empty());
  for (const auto& [name, v] : stats) EXPECT_TRUE(std::isfinite(v)) << name;
  EXPECT_EQ(stats[0].first, "policy_entropy");
  EXPECT_GT(stats[0].second, 0.0);
}

}  // namespace
}  // namespace curio::learned

namespace curio::learned {
namespace {

TEST(LearnedPolicyConfig, NoCheckpointWithoutRandomInitIsAnError) {
  LearnedPolicy p;
  try {
    p.configure(config_for(p, 1, {{"random_init", "false"}}));
    FAIL() << "an untrained policy was accepted without random_init";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint given"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(p.configure(config_for(p, 1, {{"random_init", "true"}})));
}

}  // namespace
}  // namespace curio::learned

namespace curio::learned {
namespace {

// output_init: zero_value starts both value heads of either network at V = 0 (their last
// layer is zero), zero the policy's heads too; every other weight stays as the seed drew it.
TEST(PolicyNetwork, ZeroOutputsZeroOnlyTheHeadsLastLayers) {
  for (const Architecture arch : {Architecture::kCurio, Architecture::kPaper}) {
    for (const bool policy_too : {false, true}) {
      NetConfig cfg;
      cfg.architecture = arch;
      const std::unique_ptr<PolicyNetwork> a = make_network(cfg), b = make_network(cfg);
      Rng ra(3), rb(3);
      a->init(ra);
      b->init(rb);
      b->zero_value_outputs();
      if (policy_too) b->zero_policy_outputs();
      int zeroed = 0;
      for (const nn::Parameter* q : a->parameters()) {
        const nn::Parameter* z = b->parameters().find(q->name);
        ASSERT_NE(z, nullptr) << q->name;
        bool head = false;
        for (const char* h : {"target.value.1.", "reference.value.1."})
          head = head || q->name.rfind(h, 0) == 0;  // sizes {w, w, 1}: layers 0 and 1
        for (const char* h : {"target.head.1.", "reference.head.1.", "use.head.1."})
          head = head || (policy_too && q->name.rfind(h, 0) == 0);
        if (head) {
          EXPECT_TRUE(z->value.isZero(0.0)) << q->name << " was not zeroed";
          zeroed += q->value.isZero(0.0) ? 0 : 1;
        } else {
          EXPECT_TRUE(z->value == q->value) << q->name << " changed";
        }
      }
      EXPECT_GE(zeroed, policy_too ? 5 : 2) << "every zeroed head's last weights";
    }
  }
}

// 2^32 + 64 is refused, not narrowed to 64 (the width would run small while the record
// says otherwise).
TEST(LearnedPolicy, AHiddenWidthBeyondAnIntIsRefused) {
  LearnedPolicy p;
  try {
    p.configure(config_for(p, 3, {{"hidden", "4294967360"}}));
    ADD_FAILURE() << "hidden: 2^32 + 64 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("must lie in [4, 4096]"), std::string::npos) << e.what();
  }
}

TEST(LearnedPolicy, OutputInitTakesItsThreeValuesOnly) {
  LearnedPolicy p;
  for (const char* v : {"random", "zero_value", "zero"})
    EXPECT_NO_THROW(p.configure(config_for(p, 3, {{"output_init", v}}))) << v;
  try {
    p.configure(config_for(p, 3, {{"output_init", "small"}}));
    ADD_FAILURE() << "output_init: small was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected random, zero_value or zero"), std::string::npos)
        << e.what();
  }
}
}  // namespace
}  // namespace curio::learned
