// SPDX-License-Identifier: MIT
// Unit under test: run_episode and EpisodeDialog (Algorithm 1, whole and stepped) with scripted
// plug-ins on a hand-made scene.
#include <curio/engine/rollout/rollout.hpp>

#include <gtest/gtest.h>

#include <curio/clevr/executor.hpp>
#include <curio/engine/ask/ask_session.hpp>
#include <curio/engine/rollout/metrics.hpp>

#include "support/fixtures.hpp"

namespace curio {
namespace {

class ScriptedPolicy final : public Policy {
 public:
  explicit ScriptedPolicy(std::vector<QuestionChoice> script) : script_(std::move(script)) {}
  QuestionChoice choose(const RoundState& s, Rng&) override {
    rounds_seen.push_back(s.round);
    return script_.at(next_++);
  }
  void observe(const RoundOutcome& o) override { rewards.push_back(o.reward); }
  std::vector<int> rounds_seen;
  std::vector<double> rewards;

 private:
  std::vector<QuestionChoice> script_;
  size_t next_ = 0;
};

// Confident about the listed entries (0.95 on one state), uniform elsewhere.
class ScriptedVision final : public VisualSystem {
 public:
  struct Belief {
    int object, concept_index, state;
  };
  explicit ScriptedVision(std::vector<Belief> beliefs) : beliefs_(std::move(beliefs)) {}
  void configure(const PluginConfig&, const AttributeSchema& schema) override { schema_ = schema; }
  void prepare(const DatasetRef&) override {}
  void reset(uint64_t) override { ++resets; }
  void predict(const ImageRef& image, VisualGraph& out) override {
    out.resize(schema_, static_cast<int>(image.boxes.size()));
    for (const auto& b : beliefs_) {
      auto row = out.row(b.object, b.concept_index);
      row.setConstant(0.05 / (row.size() - 1));
      row(b.state) = 0.95;
    }
  }
  void train(const TrainingRequest& r) override {
    ++trains;
    last_examples = r.examples.size();
    last_lr = r.learning_rate;
    last_active = r.concept_active;
  }
  int resets = 0, trains = 0;
  size_t last_examples = 0;
  double last_lr = 0;
  std::vector<bool> last_active;

 private:
  AttributeSchema schema_;
  std::vector<Belief> beliefs_;
};

class ProgramOracle final : public Oracle {
 public:
  Answer answer(const Question& q, const Scene& truth) override {
    return execute_program(q.program, truth);
  }
};

Dataset one_image_dataset() {
  Dataset d;
  d.name = "toy";
  d.scenes = {testing::four_object_scene()};
  d.schema = d.scenes[0].schema;
  ImageRef ref;
  ref.width = 480;
  ref.height = 320;
  ref.boxes = testing::boxes_of(d.scenes[0]);
  d.view.images = {ref};
  return d;
}

// Concept indices of the Standard schema: size 0, color 1, material 2, shape 3.
TEST(RolloutTest, ScriptedDialogGivesHandComputedRecalls) {
  const Dataset data = one_image_dataset();
  ScriptedPolicy policy({{0, 3, -1},    // "What shape is the left-most metal thing?" -> cube
                         {1, 0, -1},    // "... the closest red thing?": object 1 is blue: invalid
                         {3, 1, 2},     // reference described by nothing: ambiguous
                         {2, 1, -1},    // "What color is the right-most thing?" -> red
                         {3, 3, 2},     // "... left of the red thing": two red things: ambiguous
                         {0, 1, -1}});  // "What color is the left-most metal cube?" -> red
  // f_v: object 0 is metal (right), object 1 is red (wrong: it is blue).
  ScriptedVision vision({{0, 2, 1}, {1, 1, 1}});
  vision.configure(PluginConfig{}, *data.schema);
  ProgramOracle oracle;
  RolloutOptions options;
  options.dialog.rounds = 6;
  options.dialog.training.min_labels_per_state = 0;
  options.recognition_every = 0;
  const Agent agent{&policy, &vision, "scripted", "scripted_vision"};
  const Environment env{&data, &oracle, "program"};
  const EpisodeLog log = run_episode(env, {0}, agent, options, 1);

  ASSERT_EQ(log.rounds.size(), 7u);
  EXPECT_EQ(log.budget, 6);  // T travels with the log (curves_of reads it there)
  EXPECT_EQ(curves_of(log).rounds(), 6);
  const double expected[] = {1, 2, 2, 2, 3, 3, 4};
  for (int t = 0; t <= 6; ++t) EXPECT_DOUBLE_EQ(log.rounds[t].recall, expected[t] / 16) << t;
  EXPECT_EQ(log.rounds[1].question, "What shape is the left-most metal thing?");
  EXPECT_EQ(log.rounds[1].answer, "cube");
  EXPECT_EQ(log.rounds[2].question, "What size is the closest red thing?");
  EXPECT_EQ(log.rounds[2].kind, ReplyKind::invalid_question);
  EXPECT_EQ(log.rounds[3].kind, ReplyKind::ambiguous_question);
  EXPECT_EQ(log.rounds[4].answer, "red");
  EXPECT_EQ(log.rounds[5].question,
            "What shape is the closest thing that is left of the red thing?");
  EXPECT_EQ(log.rounds[5].kind, ReplyKind::ambiguous_question);
  EXPECT_EQ(log.rounds[6].question, "What color is the left-most metal cube?");
  EXPECT_EQ(log.rounds[0].known_bottom_up, 2);
  EXPECT_EQ(log.rounds[0].correct_bottom_up, 1);
  EXPECT_EQ(log.rounds[6].known_top_down, 3);
  EXPECT_EQ(log.rounds[6].correct_top_down, 3);
  EXPECT_EQ(policy.rewards, (std::vector<double>{1.0 / 16, 0, 0, 1.0 / 16, 0, 1.0 / 16}));
  EXPECT_EQ(log.images[0].dialog_length, 6);
  EXPECT_DOUBLE_EQ(log.images[0].threshold, 0.9);  // max(0.9, exp(-1/1))

  // V trains once on the final memory: objects 0, 1 and 2 have one-hot entries.
  EXPECT_EQ(vision.resets, 1);
  EXPECT_EQ(vision.trains, 1);
  EXPECT_EQ(vision.last_examples, 3u);
  EXPECT_DOUBLE_EQ(vision.last_lr, 1e-4);
}

TEST(RolloutTest, DialogEndsWhenEverythingIsKnownAndRecallStays) {
  const Dataset data = one_image_dataset();
  std::vector<ScriptedVision::Belief> all;
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a) all.push_back({k, a, data.scenes[0].objects[k].states[a]});
  ScriptedVision vision(all);
  vision.configure(PluginConfig{}, *data.schema);
  ScriptedPolicy policy({});  // would throw if asked
  ProgramOracle oracle;
  RolloutOptions options;
  options.dialog.rounds = 4;
  options.recognition_every = 0;
  const Agent agent{&policy, &vision, "scripted", "v"};
  const Environment env{&data, &oracle, "o"};
  const EpisodeLog log = run_episode(env, {0}, agent, options, 1);
  ASSERT_EQ(log.rounds.size(), 5u);
  for (const auto& r : log.rounds) {
    EXPECT_DOUBLE_EQ(r.recall, 1.0);
    EXPECT_FALSE(r.played);
  }
  EXPECT_TRUE(policy.rounds_seen.empty());
  EXPECT_EQ(log.images[0].dialog_length, 0);
}

// Belief correction: under dialog_end all_confirmed a memory full of bottom-up beliefs is not
// the end, and an answer overwrites a wrong bottom-up belief (f_o replaces f_v).
TEST(RolloutTest, AllConfirmedKeepsAskingAndAnAnswerCorrectsAWrongVisionBelief) {
  const Dataset data = one_image_dataset();
  const Scene& truth = data.scenes[0];
  std::vector<ScriptedVision::Belief> all;
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 4; ++a) all.push_back({k, a, truth.objects[k].states[a]});
  // Object 1's color is wrong: red (state 1) where it is blue.
  const int kColor = 1;
  for (auto& b : all)
    if (b.object == 1 && b.concept_index == kColor) b.state = 1;
  ASSERT_NE(truth.objects[1].states[kColor], 1);
  ScriptedVision vision(all);
  vision.configure(PluginConfig{}, *data.schema);
  ScriptedPolicy policy({{1, kColor, -1}, {0, 0, -1}});
  ProgramOracle oracle;
  RolloutOptions options;
  options.dialog.rounds = 2;
  options.recognition_every = 0;
  options.dialog.dialog_end = DialogEnd::all_confirmed;
  const Agent agent{&policy, &vision, "scripted", "v"};
  const Environment env{&data, &oracle, "o"};
  const EpisodeLog log = run_episode(env, {0}, agent, options, 1);
  ASSERT_EQ(log.rounds.size(), 3u);
  EXPECT_DOUBLE_EQ(log.rounds[0].recall, 15.0 / 16);  // everything known, one wrong
  ASSERT_TRUE(log.rounds[1].played) << "all_known would have ended the dialog at round 0";
  EXPECT_EQ(log.rounds[1].kind, ReplyKind::answer) << log.rounds[1].question;
  EXPECT_DOUBLE_EQ(log.rounds[1].recall, 1.0);  // the answer replaced the wrong belief
  EXPECT_DOUBLE_EQ(log.rounds[1].reward, 1.0 / 16);
  EXPECT_EQ(log.rounds[1].correct_top_down, 1);
  // Under the default rule the same memory ends the dialog before its first round.
  ScriptedPolicy silent({});
  RolloutOptions known = options;
  known.dialog.dialog_end = DialogEnd::all_known;
  const Agent agent2{&silent, &vision, "scripted", "v"};
  EXPECT_EQ(run_episode(env, {0}, agent2, known, 1).images[0].dialog_length, 0);
}

TEST(GraphMemoryTest, AllConfirmedNeedsEveryEntryFromAnAnswer) {
  const Dataset data = one_image_dataset();
  GraphMemory m(*data.schema, 2);
  EXPECT_FALSE(m.all_confirmed());
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 4; ++a) m.set_one_hot(k, a, 0, BeliefSource::bottom_up);
  EXPECT_TRUE(m.all_one_hot());
  EXPECT_FALSE(m.all_confirmed());
  EXPECT_TRUE(dialog_done(m, DialogEnd::all_known));
  EXPECT_FALSE(dialog_done(m, DialogEnd::all_confirmed));
  EXPECT_FALSE(dialog_done(m, DialogEnd::budget));
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 4; ++a) m.apply_answer(k, a, 1);
  EXPECT_TRUE(m.all_confirmed());
  EXPECT_TRUE(dialog_done(m, DialogEnd::all_confirmed));
}

TEST(RolloutTest, ConceptsWaitForEnoughLabels) {
  const Dataset data = one_image_dataset();
  ScriptedVision vision({{0, 2, 1}});  // one material label from f_v
  vision.configure(PluginConfig{}, *data.schema);
  ScriptedPolicy policy({{2, 1, -1}});  // one color label from an answer
  ProgramOracle oracle;
  RolloutOptions options;
  options.dialog.rounds = 1;
  options.recognition_every = 0;
  options.dialog.training.min_labels_per_state = 0;
  const Agent agent{&policy, &vision, "scripted", "v"};
  const Environment env{&data, &oracle, "o"};
  run_episode(env, {0}, agent, options, 1);
  EXPECT_EQ(vision.last_active, (std::vector<bool>{true, true, true, true}));

  ScriptedPolicy policy2({{2, 1, -1}});
  options.dialog.training.min_labels_per_state = 1;  // material needs 2 labels, color needs 6
  const Agent agent2{&policy2, &vision, "scripted", "v"};
  const int trains_before = vision.trains;
  run_episode(env, {0}, agent2, options, 1);
  EXPECT_EQ(vision.trains, trains_before) << "no concept has 1 x n_a labels yet";
}

TEST(RolloutTest, IllegalChoiceNamesThePolicy) {
  const Dataset data = one_image_dataset();
  ScriptedVision vision({});
  vision.configure(PluginConfig{}, *data.schema);
  ScriptedPolicy policy({{9, 0, -1}});
  ProgramOracle oracle;
  RolloutOptions options;
  options.dialog.rounds = 1;
  const Agent agent{&policy, &vision, "scripted", "v"};
  const Environment env{&data, &oracle, "o"};
  try {
    run_episode(env, {0}, agent, options, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_STREQ(e.what(),
                 "plug-in 'scripted': choose() returned an illegal choice (target 9, "
                 "concept 0, reference -1) for 4 objects and 4 concepts");
  }
}

// ---- EpisodeDialog: the same Algorithm 1, stepped by hand --------------------------------

// Every entry of the scene at its true state: f_v makes the whole memory one-hot.
std::vector<ScriptedVision::Belief> every_true_belief(const Scene& truth) {
  std::vector<ScriptedVision::Belief> all;
  for (int k = 0; k < truth.num_objects(); ++k)
    for (int a = 0; a < 4; ++a) all.push_back({k, a, truth.objects[k].states[a]});
  return all;
}

// The Oracle's reply as a person who knows the scene would give it, for choices from outside.
Answer true_answer(const Scene& truth, const QuestionChoice& c) {
  Answer a;
  a.kind = ReplyKind::answer;
  a.concept_index = c.concept_index;
  a.state = truth.objects[c.target].states[c.concept_index];
  a.value = truth.schema->concepts[c.concept_index].states[a.state];
  return a;
}

const std::vector<QuestionChoice> kTwoImageScript = {
    {0, 3, -1}, {1, 0, -1}, {2, 1, -1}, {3, 3, 2}, {0, 1, -1}, {2, 0, -1}, {1, 1, -1}, {3, 0, -1}};

TEST(EpisodeDialogTest, SteppingByHandIsRunEpisode) {
  const Dataset data = one_image_dataset();
  RolloutOptions options;
  options.dialog.rounds = 4;
  options.dialog.training.min_labels_per_state = 0;
  options.recognition_every = 0;
  ProgramOracle oracle;
  const Environment env{&data, &oracle, "program"};

  ScriptedPolicy p1(kTwoImageScript);
  ScriptedVision v1({{0, 2, 1}, {1, 1, 1}});
  v1.configure(PluginConfig{}, *data.schema);
  const EpisodeLog log = run_episode(env, {0, 0}, Agent{&p1, &v1, "scripted", "v"}, options, 7);

  ScriptedPolicy p2(kTwoImageScript);
  ScriptedVision v2({{0, 2, 1}, {1, 1, 1}});
  v2.configure(PluginConfig{}, *data.schema);
  const Agent agent{&p2, &v2, "scripted", "v"};
  EpisodeDialog dialog(*data.schema, agent, options, 2, 7);
  std::vector<RoundRecord> rows;
  for (int i = 0; i < 2; ++i) {
    const ImageRecord image = dialog.begin_image(env.image(0), &env.truth(0), 0);
    EXPECT_EQ(image.image, i);
    EXPECT_DOUBLE_EQ(image.threshold, log.images[i].threshold);
    rows.push_back(dialog.record(0));
    while (!dialog.done()) {
      const Question& q = dialog.ask();
      ASSERT_EQ(dialog.pending(), &q);
      rows.push_back(dialog.answer(env.answer(q, env.truth(0))));
      EXPECT_EQ(dialog.pending(), nullptr);
      EXPECT_EQ(dialog.last_question()->choice, rows.back().choice);
    }
    EXPECT_EQ(dialog.round(), log.images[i].dialog_length);
    dialog.end_image();
  }
  dialog.end_episode();

  ASSERT_EQ(rows.size(), log.rounds.size());  // every round played: nothing ends early
  for (size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r].image, log.rounds[r].image) << r;
    EXPECT_EQ(rows[r].round, log.rounds[r].round) << r;
    EXPECT_EQ(rows[r].played, log.rounds[r].played) << r;
    EXPECT_EQ(rows[r].question, log.rounds[r].question) << r;
    EXPECT_EQ(rows[r].answer, log.rounds[r].answer) << r;
    EXPECT_DOUBLE_EQ(rows[r].recall, log.rounds[r].recall) << r;
    EXPECT_DOUBLE_EQ(rows[r].reward, log.rounds[r].reward) << r;
    EXPECT_EQ(rows[r].known_top_down, log.rounds[r].known_top_down) << r;
  }
  EXPECT_EQ(p2.rounds_seen, p1.rounds_seen);
  EXPECT_EQ(p2.rewards, p1.rewards);
  EXPECT_EQ(v2.trains, v1.trains);
  EXPECT_EQ(v2.last_examples, v1.last_examples);
  EXPECT_DOUBLE_EQ(v2.last_lr, v1.last_lr);  // image 2's rate: 1e-4 * 0.99
}

// done() is the budget or protocol.dialog_end, for each of its values; the choices come from
// outside (no policy), the replies too.
TEST(EpisodeDialogTest, DoneHonoursEachDialogEnd) {
  const Dataset data = one_image_dataset();
  const Scene& truth = data.scenes[0];
  ScriptedVision vision(every_true_belief(truth));
  vision.configure(PluginConfig{}, *data.schema);
  const Agent outside{nullptr, &vision, "", "v"};
  // (rule, rounds answered when done() first holds): all_known is over before any question,
  // all_confirmed once each of the 16 entries is confirmed, budget only at T = 20.
  for (const auto& [end, rounds] : std::vector<std::pair<DialogEnd, int>>{
           {DialogEnd::all_known, 0}, {DialogEnd::all_confirmed, 16}, {DialogEnd::budget, 20}}) {
    RolloutOptions options;
    options.dialog.rounds = 20;
    options.dialog.dialog_end = end;
    EpisodeDialog dialog(*data.schema, outside, options, 1, 1);
    dialog.begin_image(data.view.images[0], &truth, 0);
    for (int entry = 0; !dialog.done(); ++entry) {
      const QuestionChoice c{entry / 4 % 4, entry % 4, -1};
      dialog.answer(true_answer(truth, dialog.ask(c).choice));
    }
    EXPECT_EQ(dialog.round(), rounds) << dialog_end_name(end);
    EXPECT_DOUBLE_EQ(dialog.record(dialog.round()).recall, 1.0);
  }
}

// curio-ask's case: nobody knows the truth, so recall and reward are 0, and the policy
// observes 0; the memory still takes the reply.
TEST(EpisodeDialogTest, WithoutATruthRecallAndRewardAreZero) {
  const Dataset data = one_image_dataset();
  ScriptedPolicy policy({{2, 1, -1}});
  ScriptedVision vision({});
  vision.configure(PluginConfig{}, *data.schema);
  const Agent agent{&policy, &vision, "scripted", "v"};
  RolloutOptions options;
  options.dialog.rounds = 1;
  EpisodeDialog dialog(*data.schema, agent, options, 1, 1);
  dialog.begin_image(data.view.images[0], nullptr, 0);
  const QuestionChoice c = dialog.ask().choice;
  const RoundRecord r = dialog.answer(true_answer(data.scenes[0], c));
  EXPECT_TRUE(r.played);
  EXPECT_EQ(r.answer, "red");
  EXPECT_EQ(r.recall, 0.0);
  EXPECT_EQ(policy.rewards, (std::vector<double>{0.0}));
  EXPECT_EQ(dialog.memory().known_state(2, 1), data.scenes[0].objects[2].states[1]);
  EXPECT_TRUE(dialog.done());
}

TEST(EpisodeDialogTest, RefusesAnAnswerWithoutAQuestionAndAnIllegalChoice) {
  const Dataset data = one_image_dataset();
  ScriptedPolicy policy({});
  ScriptedVision vision({});
  vision.configure(PluginConfig{}, *data.schema);
  const Agent agent{&policy, &vision, "scripted", "v"};
  RolloutOptions options;
  EpisodeDialog dialog(*data.schema, agent, options, 1, 1);
  dialog.begin_image(data.view.images[0], &data.scenes[0], 0);
  EXPECT_THROW(dialog.answer(Answer{}), Error);
  try {
    dialog.ask(QuestionChoice{0, 1, 0});  // the target as its own reference
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("plug-in 'scripted': choose() returned an illegal choice"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(dialog.pending(), nullptr);
}

// Issue 29: a person's label sets the entry one-hot top-down, as an answer would, without a
// round, without the policy being told, and with the pending question left waiting; an
// entry the image does not have is refused.
TEST(EpisodeDialogTest, ALabelSetsItsEntryAndUsesNoRound) {
  const Dataset data = one_image_dataset();
  ScriptedPolicy policy({{2, 1, -1}, {0, 0, -1}});
  ScriptedVision vision({});
  vision.configure(PluginConfig{}, *data.schema);
  const Agent agent{&policy, &vision, "scripted", "v"};
  RolloutOptions options;
  options.dialog.rounds = 2;
  EpisodeDialog dialog(*data.schema, agent, options, 1, 1);
  EXPECT_THROW(dialog.label(0, 0, 0), Error);  // no image yet
  dialog.begin_image(data.view.images[0], nullptr, 0);
  const Question& asked = dialog.ask();
  const std::string text = asked.text;
  dialog.label(1, 3, 2);
  EXPECT_EQ(dialog.memory().known_state(1, 3), 2);
  EXPECT_EQ(dialog.memory().source(1, 3), BeliefSource::top_down);
  EXPECT_EQ(dialog.round(), 0);
  ASSERT_NE(dialog.pending(), nullptr);
  EXPECT_EQ(dialog.pending()->text, text);
  EXPECT_TRUE(policy.rewards.empty());  // observe() was not called
  const int objects = dialog.memory().num_objects();
  EXPECT_THROW(dialog.label(objects, 0, 0), Error);
  EXPECT_THROW(dialog.label(0, 4, 0), Error);
  EXPECT_THROW(dialog.label(0, 0, 2), Error);  // size has two states
  EXPECT_THROW(dialog.label(-1, 0, 0), Error);
}

// Issue 29: a session file's labels replay where they were given, and an edited label (a
// state the concept lacks, a round it was not given after) is refused naming the entry.
TEST(EpisodeDialogTest, ASessionsLabelsReplayAndEditedOnesAreRefused) {
  Dataset data = one_image_dataset();
  data.directory = "toy";
  ScriptedVision vision({});
  vision.configure(PluginConfig{}, *data.schema);
  const std::vector<QuestionChoice> script = {{2, 1, -1}, {0, 0, -1}, {1, 0, -1}};
  AskConfig config;
  config.dialog.rounds = 3;
  ScriptedPolicy first_policy(script);
  AskSession first(data, first_policy, "scripted", vision, "v", config);
  first.label(0, 1, "color", "blue");
  first.answer(kInvalidReply);
  first.label(0, 3, "shape", "cube");
  const nlohmann::json file = nlohmann::json::parse(first.session_json().dump());
  ASSERT_EQ(file["answers"].size(), 3u);
  EXPECT_EQ(file["answers"][2]["round"], 1);
  const auto replayed = [&](const nlohmann::json& f) {
    ScriptedPolicy policy(script);
    AskSession again(data, policy, "scripted", vision, "v", config);
    again.replay(f, "s.json");
    return again.state_json();
  };
  EXPECT_EQ(replayed(file), first.state_json());
  EXPECT_EQ(first.state_json()["beliefs"][1]["concepts"][1]["source"], "label");
  const auto refusal = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json edited = file;
    edited["answers"][2][key] = value;
    try {
      replayed(edited);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("replayed");
  };
  EXPECT_NE(refusal("label", "pink").find("s.json: answers[2]: 'pink' is not a state of shape"),
            std::string::npos)
      << refusal("label", "pink");
  EXPECT_NE(refusal("round", 0)
                .find("s.json: answers[2].round: a label given after 0 answers replays after 1"),
            std::string::npos)
      << refusal("round", 0);
  EXPECT_NE(refusal("object", "x").find("answers[2].object: expected an integer"),
            std::string::npos);
}

// curio-ask has no end-of-dialog rule of its own: the same memory ends the dialog under
// all_known and does not under budget or all_confirmed.
TEST(EpisodeDialogTest, AskSessionEndsADialogByDialogEnd) {
  Dataset data = one_image_dataset();
  data.directory = "toy";
  ScriptedVision vision(every_true_belief(data.scenes[0]));
  vision.configure(PluginConfig{}, *data.schema);
  for (const DialogEnd end : {DialogEnd::all_known, DialogEnd::all_confirmed, DialogEnd::budget}) {
    ScriptedPolicy policy({{0, 0, -1}, {1, 0, -1}});
    AskConfig config;
    config.dialog.rounds = 2;
    config.dialog.dialog_end = end;
    AskSession session(data, policy, "scripted", vision, "v", config);
    EXPECT_EQ(session.question() == nullptr, end == DialogEnd::all_known) << dialog_end_name(end);
    if (end == DialogEnd::all_known) continue;
    session.answer(data.schema->concepts[0].states[data.scenes[0].objects[0].states[0]]);
    session.answer(kInvalidReply);
    EXPECT_EQ(session.question(), nullptr) << "the budget of 2 is spent";
    EXPECT_EQ(session.round(), 2);
  }
}

TEST(MetricsTest, RecallAtAucAndStatistics) {
  FoldCurves f;
  f.recall = {{0.0, 0.5, 1.0}, {0.0, 0.0, 0.5}};
  EXPECT_DOUBLE_EQ(recall_at(f, 0), 0.0);
  EXPECT_DOUBLE_EQ(recall_at(f, 1), 0.25);
  EXPECT_DOUBLE_EQ(recall_at(f, 2), 0.75);
  // Image 1: (0.25 + 0.75) / 2 = 0.5; image 2: (0 + 0.25) / 2 = 0.125.
  EXPECT_DOUBLE_EQ(recall_auc(f), 0.3125);
  const Statistic s = statistic({0.2, 0.4, 0.6});
  EXPECT_DOUBLE_EQ(s.mean, 0.4);
  EXPECT_NEAR(s.std, 0.2, 1e-12);
  EXPECT_NEAR(s.ci95, 4.303 * 0.2 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(s.n, 3);
}

}  // namespace
}  // namespace curio
