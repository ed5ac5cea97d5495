// SPDX-License-Identifier: MIT
// curio-ask (docs/ask.md): the engine against run_episode, and the real tool over HTTP and a
// pipe. The test plays the person: it answers every question by running the question's
// program on the true scene graph of data/clevr-real, exactly as the `clevr` Oracle would.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <curio/clevr/executor.hpp>
#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>
#include <curio/engine/ask/ask_session.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/rollout/rollout.hpp>

#include "support/ask_client.hpp"
#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::AskProcess;
using curio::testing::http;
using curio::testing::Http;
using curio::testing::kJson;
using curio::testing::read_text;
using curio::testing::run_command;
using curio::testing::shell_quote;
using nlohmann::json;

const std::string kBin = CURIO_TEST_BIN_DIR;
const std::string kAsk = curio::testing::ask_binary();

bool ask_built() { return fs::exists(kAsk); }
#define REQUIRE_CURIO_ASK()                                                            \
  if (!ask_built())                                                                    \
  GTEST_SKIP() << "curio-ask was not built: cpp-httplib was not found when CMake ran " \
                  "(apt-get install libcpp-httplib-dev, or scripts/setup.sh, then re-run cmake)"

// ---- the person ------------------------------------------------------------------------------

curio::Program program_of(const json& nodes) {
  curio::Program p;
  for (const auto& n : nodes)
    p.push_back({n["function"].get<std::string>(), n["inputs"].get<std::vector<int>>(),
                 n["value_inputs"].get<std::vector<std::string>>()});
  return p;
}

/// What the Oracle replies to a program on the true scene, as a curio-ask choice.
std::string truthful_reply(const curio::Program& program, const curio::Scene& truth) {
  const curio::Answer a = curio::execute_program(program, truth);
  return a.valid() ? a.value : curio::reply_kind_name(a.kind);
}

/// Share of the image's entries the memory (as /api/state shows it) holds at the true state.
double recall_of(const json& state, const curio::Scene& truth) {
  int hit = 0, total = 0;
  for (const auto& o : state["beliefs"]) {
    const int k = o["object"];
    for (size_t a = 0; a < o["concepts"].size(); ++a) {
      const auto& c = o["concepts"][a];
      ++total;
      hit += !c["state"].is_null() &&
             c["state"] == truth.schema->concepts[a].states[truth.objects[k].states[a]];
    }
  }
  return total ? static_cast<double>(hit) / total : 0.0;
}

// ---- the data --------------------------------------------------------------------------------

class CurioAskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("CURIO_CACHE_DIR", (dir() / "cache").c_str(), 1);
    const std::string real = CURIO_TEST_DATA_DIR "/clevr-real";
    const auto r = run_command(
        kBin + "/curio-data import-clevr --scenes " + shell_quote(real + "/scenes.json") +
            " --images " + shell_quote(real + "/images") + " --out " + shell_quote(data().string()),
        dir() / "import");
    ASSERT_EQ(r.exit_code, 0) << r.all();
    truth_ = curio::read_scene_file((data() / "scenes.json").string(), curio::load_schema("clevr"))
                 .scenes;
    ASSERT_EQ(truth_.size(), 30u);
  }
  const fs::path& dir() const { return scratch_.path(); }
  fs::path data() const { return dir() / "clevr"; }
  std::vector<std::string> base_args(const fs::path& session) const {
    return {"--data",    data().string(),  "--schema", "clevr",
            "--session", session.string(), "--port",   "0"};
  }
  /// Answers the pending question truthfully; returns the new state.
  json answer_truthfully(int port, const json& state) {
    const std::string reply = truthful_reply(program_of(state["question"]["program"]),
                                             truth_[state["image_index"].get<int>()]);
    const Http r =
        http(port, "POST", "/api/answer",
             json{{"question_id", state["question"]["id"]}, {"answer", reply}}.dump(), kJson);
    EXPECT_EQ(r.status, 200) << r.body;
    return r.parsed();
  }

  curio::testing::ScratchDir scratch_{"curio_ask"};
  std::vector<curio::Scene> truth_;
};

// ---- the engine ------------------------------------------------------------------------------

// A person who answers as the `clevr` Oracle gets run_episode's dialog, reply for reply.
TEST_F(CurioAskTest, SessionWithATruthfulPersonIsRunEpisode) {
  const curio::Dataset d = curio::load_dataset(data().string(), "clevr", "real", true);
  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  auto slot = [](const std::string& type) {
    curio::PluginSlot s;
    s.type = s.label = type;
    s.file = "test";
    return s;
  };
  const std::string cache = (dir() / "cache").string();
  const curio::BoundPlugin policy(registry, curio::PluginKind::policy, slot("entropy"), "policy",
                                  ".", cache);
  const curio::BoundPlugin vision(registry, curio::PluginKind::visual_system,
                                  slot("clevr_features"), "vision", ".", cache);
  const curio::BoundPlugin oracle(registry, curio::PluginKind::oracle, slot("clevr"), "oracle", ".",
                                  cache);
  const uint64_t seed = 11;
  const int rounds = 12;

  std::vector<int> all(d.size());
  for (int i = 0; i < d.size(); ++i) all[i] = i;
  curio::RolloutOptions ro;
  ro.dialog.rounds = rounds;
  ro.recognition_every = 0;
  auto p1 = policy.make_policy(seed);
  auto v1 = vision.make_vision(seed, *d.schema);
  auto o1 = oracle.make_oracle(seed);
  v1->prepare(d.view);
  const curio::Agent agent{p1.get(), v1.get(), "entropy", "clevr_features"};
  const curio::Environment env{&d, o1.get(), "clevr"};
  const curio::EpisodeLog log = curio::run_episode(env, all, agent, ro, seed);

  auto p2 = policy.make_policy(seed);
  auto v2 = vision.make_vision(seed, *d.schema);
  v2->prepare(d.view);
  curio::AskConfig config;
  config.vision = "clevr_features";
  config.dialog.rounds = rounds;
  config.seed = seed;
  curio::AskSession s(d, *p2, "entropy", *v2, "clevr_features", config);
  size_t row = 0;
  int played = 0;
  while (!s.done()) {
    const int image = s.position();
    ASSERT_LT(row, log.rounds.size());
    EXPECT_EQ(log.rounds[row].round, 0);
    EXPECT_DOUBLE_EQ(log.rounds[row].recall, s.memory().recall(d.scenes[image]))
        << "image " << image;
    ++row;
    while (const curio::Question* q = s.question()) {
      const curio::RoundRecord& r = log.rounds[row++];
      ASSERT_TRUE(r.played) << "image " << image << " round " << r.round;
      EXPECT_EQ(r.choice, q->choice);
      EXPECT_EQ(r.question, q->text);
      s.answer(truthful_reply(q->program, d.scenes[image]));
      EXPECT_EQ(r.answer, s.answers().back().reply);
      EXPECT_DOUBLE_EQ(r.recall, s.memory().recall(d.scenes[image]));
      ++played;
    }
    for (; row < log.rounds.size() && log.rounds[row].image == s.position() &&
           log.rounds[row].round > 0;
         ++row)
      EXPECT_FALSE(log.rounds[row].played) << "run_episode asked more on image " << image;
    s.next_image();
  }
  EXPECT_EQ(row, log.rounds.size());
  EXPECT_GT(played, 100);
}

// The one reader option ask mode needs: attributes may be missing, never wrong.
TEST(CurioAskReader, LabelsAreOptionalOnlyWhenAsked) {
  const auto schema = curio::load_schema("clevr");
  const std::string file = R"({"scenes": [{"image_filename": "a.png", "image_index": 0,
      "objects": [{"bbox": [0, 0, 10, 10], "color": "red"}, {"bbox": [20, 0, 30, 10]}]}]})";
  const auto scenes =
      curio::parse_scene_json(file, "s.json", schema, curio::LabelPolicy::optional).scenes;
  ASSERT_EQ(scenes.size(), 1u);
  EXPECT_EQ(scenes[0].objects[0].states, (std::vector<int>{-1, 1, -1, -1}));
  EXPECT_EQ(scenes[0].objects[1].states, (std::vector<int>{-1, -1, -1, -1}));
  EXPECT_THROW(curio::parse_scene_json(file, "s.json", schema), curio::ConfigError);
  std::string wrong = file;
  wrong.replace(wrong.find("red"), 3, "plaid");
  EXPECT_THROW(curio::parse_scene_json(wrong, "s.json", schema, curio::LabelPolicy::optional),
               curio::ConfigError);
}

// ---- the web tool ----------------------------------------------------------------------------

TEST_F(CurioAskTest, HelpAndRefusedHost) {
  REQUIRE_CURIO_ASK();
  const auto help = run_command(shell_quote(kAsk) + " --help", dir() / "help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--export-labels"), std::string::npos) << help.out;
  const auto open = run_command(shell_quote(kAsk) + " --data " + shell_quote(data().string()) +
                                    " --schema clevr --host 0.0.0.0 --session " +
                                    shell_quote((dir() / "s.json").string()),
                                dir() / "host");
  EXPECT_EQ(open.exit_code, 1);
  EXPECT_EQ(open.err,
            "curio-ask: --host 0.0.0.0 lets other machines in: pass --token T as well "
            "(every request must then carry it)\n");
  EXPECT_FALSE(fs::exists(dir() / "s.json"));
}

// The whole dataset answered through the JSON API: the state, a restart that resumes to the
// same state, the session file, recall that rises as the visual system learns, and labels
// that curio-data import-boxes accepts.
TEST_F(CurioAskTest, WebDialogResumesLearnsAndExportsLabels) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "session.json";
  std::vector<std::string> first = base_args(session);
  first.insert(first.end(), {"--policy", "entropy"});
  auto server = std::make_unique<AskProcess>(first, dir(), "first");
  ASSERT_TRUE(server->ready()) << server->output();
  int port = server->port();

  json state = http(port, "GET", "/api/state").parsed();
  ASSERT_TRUE(state.is_object());
  EXPECT_EQ(state["images"], 30);
  EXPECT_EQ(state["image_index"], 0);
  EXPECT_EQ(state["round"], 0);
  EXPECT_EQ(state["image"], truth_[0].image_filename);
  EXPECT_EQ(state["beliefs"].size(), truth_[0].objects.size());
  ASSERT_TRUE(state["question"].is_object());
  const json& q = state["question"];
  const std::vector<std::string> choices = q["choices"];
  ASSERT_GE(choices.size(), 4u);
  EXPECT_EQ(choices[choices.size() - 2], "ambiguous_question");
  EXPECT_EQ(choices.back(), "invalid_question");
  EXPECT_NE(q["text"].get<std::string>().find('?'), std::string::npos);
  EXPECT_EQ(http(port, "GET", "/").status, 200);
  const Http image = http(port, "GET", "/image/" + truth_[0].image_filename);
  EXPECT_EQ(image.status, 200);
  EXPECT_EQ(image.body.substr(1, 3), "PNG");

  std::vector<double> first_recall(30, -1), final_recall(30, -1);
  int answers = 0, trainings = 0, changed = 0;
  auto play_until = [&](int stop_image) {
    while (!state["done"].get<bool>() && state["image_index"].get<int>() < stop_image) {
      const int i = state["image_index"];
      if (state["round"] == 0) first_recall[i] = recall_of(state, truth_[i]);
      if (state["question"].is_object()) {
        state = answer_truthfully(port, state);
        ++answers;
        ASSERT_EQ(state["round"], state["last"]["round"]);
        continue;
      }
      final_recall[i] = recall_of(state, truth_[i]);
      int known = 0;
      for (const auto& o : state["beliefs"])
        for (const auto& c : o["concepts"]) known += !c["state"].is_null();
      const size_t entries = 4 * state["beliefs"].size();
      const Http next = http(port, "POST", "/api/next", json{{"image", i}}.dump(), kJson);
      ASSERT_EQ(next.status, 200) << next.body;
      state = next.parsed();
      // What the visual system trained on after image i, and how its guesses there changed.
      const json& t = state["trained"];
      EXPECT_EQ(t["image"], i);
      EXPECT_EQ(t["labels"], known);
      EXPECT_EQ(t["guesses"], entries);
      EXPECT_LE(t["changed"].get<int>(), t["guesses"].get<int>());
      trainings += t["trained"].get<bool>();
      changed += t["changed"].get<int>();
    }
  };
  play_until(10);
  // Mid-image 10: two replies, then a restart.
  for (int k = 0; k < 2 && state["question"].is_object(); ++k) {
    if (state["round"] == 0) first_recall[10] = recall_of(state, truth_[10]);
    state = answer_truthfully(port, state);
    ++answers;
  }
  const json before = http(port, "GET", "/api/state").parsed();
  EXPECT_EQ(server->stop(), 0) << server->output();
  const json saved = json::parse(read_text(session));
  EXPECT_EQ(saved["format"], "curio-ask-session");
  EXPECT_EQ(saved["config"]["policy"], "entropy");
  EXPECT_EQ(saved["config"]["vision"], "clevr_features");
  EXPECT_EQ(saved["answers"].size(), static_cast<size_t>(answers));
  EXPECT_EQ(saved["position"]["image"], 10);
  EXPECT_EQ(saved["position"]["round"], before["round"]);
  EXPECT_EQ(saved["answers"].back()["question"], before["last"]["text"]);

  // Restart with only --data, --schema and --session: it replays to the very same state.
  server = std::make_unique<AskProcess>(base_args(session), dir(), "second");
  ASSERT_TRUE(server->ready()) << server->output();
  port = server->port();
  EXPECT_EQ(http(port, "GET", "/api/state").parsed(), before);
  EXPECT_NE(server->output().find("resumed at image 11"), std::string::npos) << server->output();

  play_until(1000);
  ASSERT_TRUE(state["done"].get<bool>()) << state.dump();
  EXPECT_TRUE(state["question"].is_null());

  // The person's answers fill each memory, and from about the tenth image on the visual
  // system, trained on them, already knows a good part of each new image before any question.
  double early = 0, late = 0, answered = 0;
  for (int i = 0; i < 10; ++i) early += first_recall[i] / 10;
  for (int i = 20; i < 30; ++i) late += first_recall[i] / 10;
  for (int i = 0; i < 30; ++i) answered += final_recall[i] / 30;
  EXPECT_LT(early, 0.05);
  EXPECT_GT(late, early + 0.2) << "recall after f_v: first ten images " << early << ", last ten "
                               << late;
  EXPECT_GT(answered, 0.5);
  EXPECT_GT(trainings, 10);
  EXPECT_GT(changed, 0);

  // Labels: complete objects only, nearly all true (a question about a wrongly believed
  // object can pin its answer on the wrong one), and import-boxes reads them.
  const fs::path labels = dir() / "session.labels.json";
  ASSERT_TRUE(fs::exists(labels));
  EXPECT_EQ(state["labels_file"], labels.string());
  // The end names the files written and the commands that use the labels; the first runs.
  const json& end = state["end"];
  EXPECT_EQ(end["files"], (json{session.string(), labels.string()}));
  ASSERT_EQ(end["commands"].size(), 2u);
  const std::string make_dataset = end["commands"][0];
  EXPECT_EQ(make_dataset.rfind("curio-data import-boxes --labels " + labels.string(), 0), 0u)
      << make_dataset;
  EXPECT_EQ(end["commands"][1].get<std::string>().rfind("curio-run ", 0), 0u);
  EXPECT_NE(end["stop"].get<std::string>().find("Ctrl-C"), std::string::npos);
  const auto made = run_command(kBin + "/" + make_dataset, dir() / "end-command");
  EXPECT_EQ(made.exit_code, 0) << made.all();
  EXPECT_TRUE(fs::exists(dir() / "session-dataset" / "scenes.json"));
  EXPECT_NE(server->output().find("every image is done. Written: " + session.string()),
            std::string::npos)
      << server->output();
  const json exported = json::parse(read_text(labels));
  json so_far = http(port, "GET", "/api/labels").parsed();
  ASSERT_TRUE(so_far["incomplete"].is_array());
  so_far.erase("incomplete");
  EXPECT_EQ(exported, so_far);
  int objects = 0, right = 0, total = 0;
  for (const auto& im : exported["images"]) {
    const std::string file = im["file"];
    const auto scene = std::find_if(truth_.begin(), truth_.end(), [&](const curio::Scene& s) {
      return s.image_filename == file;
    });
    ASSERT_NE(scene, truth_.end()) << file;
    for (const auto& o : im["objects"]) {
      ++objects;
      const auto& truth = scene->objects[o["object"].get<int>()];
      ASSERT_EQ(o["labels"].size(), 4u);
      for (int a = 0; a < 4; ++a) {
        const auto& c = scene->schema->concepts[a];
        ++total;
        right += o["labels"][c.name] == c.states[truth.states[a]];
      }
    }
  }
  // Few objects get all four answers: once the visual system knows an entry, the entropy
  // policy no longer asks about it (13 objects with --seed 0).
  EXPECT_GE(objects, 10);
  EXPECT_GT(right, 0.9 * total) << right << " of " << total;
  const auto import =
      run_command(kBin + "/curio-data import-boxes --labels " + shell_quote(labels.string()) +
                      " --images " + shell_quote((data() / "images").string()) +
                      " --schema clevr --out " + shell_quote((dir() / "relabelled").string()),
                  dir() / "reimport");
  ASSERT_EQ(import.exit_code, 0) << import.all();
  EXPECT_NE(import.out.find(std::to_string(objects) + " objects"), std::string::npos) << import.out;
  // Done is done: nothing more to answer.
  EXPECT_EQ(http(port, "POST", "/api/next", R"({"image": 30})", kJson).status, 409);
  EXPECT_EQ(
      http(port, "POST", "/api/answer", R"({"question_id": 0, "answer": "red"})", kJson).status,
      409);
}

TEST_F(CurioAskTest, BadRequestsGet4xxAndChangeNothing) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "session.json";
  AskProcess server(base_args(session), dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  const json state = http(port, "GET", "/api/state").parsed();
  ASSERT_TRUE(state["question"].is_object());
  ASSERT_EQ(state["question"]["id"], 0);
  const std::string file = read_text(session);

  struct Case {
    std::string method, target, body;
    std::vector<std::string> headers;
    int status;
  };
  const std::vector<Case> cases = {
      {"POST", "/api/answer", "{not json", kJson, 400},
      {"POST", "/api/answer", "[1, 2]", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": 0, "reply": "red"})", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": 0, "answer": 3})", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": 0, "answer": "no_such_state"})", kJson, 400},
      {"POST", "/api/answer", R"({"answer": "red"})", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": "0", "answer": "red"})", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": -1, "answer": "red"})", kJson, 400},
      {"POST", "/api/answer", R"({"question_id": 0.5, "answer": "red"})", kJson, 400},
      {"POST",
       "/api/answer",
       R"({"question_id": 0, "answer": "red"})",
       {"Content-Type: text/plain"},
       415},
      {"POST", "/api/next", "{}", kJson, 400},
      {"POST", "/api/next", R"({"image": "0"})", kJson, 400},
      {"POST", "/api/answer", std::string(100000, 'x'), kJson, 413},
      {"GET", "/image/../scenes.json", "", {}, 400},
      {"GET", "/image/..%2Fscenes.json", "", {}, 400},
      {"GET", "/image/%2Fetc%2Fpasswd", "", {}, 400},
      {"GET", "/image/nothing.png", "", {}, 404},
      {"GET", "/api/nothing", "", {}, 404},
      {"GET", "/api/state", "", {"Host: attacker.example"}, 403},
  };
  for (const Case& c : cases) {
    const Http r = http(port, c.method, c.target, c.body, c.headers);
    EXPECT_EQ(r.status, c.status) << c.method << " " << c.target << " " << c.body.substr(0, 40);
    const json error = r.parsed();
    EXPECT_TRUE(error.is_object() && error.contains("error")) << c.target << ": " << r.body;
  }
  EXPECT_EQ(read_text(session), file);
  EXPECT_EQ(http(port, "GET", "/api/state").parsed(), state);

  // A reply when no question waits: spend the budget on refusals, then answer once more.
  const fs::path short_session = dir() / "short.json";
  AskProcess one(
      std::vector<std::string>{"--data", data().string(), "--schema", "clevr", "--session",
                               short_session.string(), "--port", "0", "--rounds", "1"},
      dir(), "short");
  ASSERT_TRUE(one.ready()) << one.output();
  EXPECT_EQ(http(one.port(), "POST", "/api/answer",
                 R"({"question_id": 0, "answer": "invalid_question"})", kJson)
                .status,
            200);
  const std::string after_one = read_text(short_session);
  const Http late = http(one.port(), "POST", "/api/answer",
                         R"({"question_id": 1, "answer": "invalid_question"})", kJson);
  EXPECT_EQ(late.status, 409) << late.body;
  EXPECT_EQ(read_text(short_session), after_one);
}

TEST_F(CurioAskTest, TokenIsRequiredOnEveryRequest) {
  REQUIRE_CURIO_ASK();
  // 127.0.0.2 is this machine too, but not a name curio-ask trusts without a token.
  std::vector<std::string> args = base_args(dir() / "session.json");
  args.insert(args.end(), {"--host", "127.0.0.2", "--token", "s3cret"});
  AskProcess server(args, dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  EXPECT_NE(server.output().find("?token=s3cret"), std::string::npos);
  const std::string ip = "127.0.0.2";
  EXPECT_EQ(http(port, "GET", "/api/state", "", {}, ip).status, 401);
  EXPECT_EQ(http(port, "GET", "/", "", {}, ip).status, 401);
  EXPECT_EQ(http(port, "GET", "/api/state", "", {"Authorization: Bearer wrong"}, ip).status, 401);
  EXPECT_EQ(http(port, "GET", "/api/state?token=s3cre", "", {}, ip).status, 401);
  EXPECT_EQ(http(port, "POST", "/api/next", R"({"image": 0})", kJson, ip).status, 401);
  EXPECT_EQ(http(port, "GET", "/image/" + truth_[0].image_filename, "", {}, ip).status, 401);
  EXPECT_EQ(http(port, "GET", "/api/state", "", {"Authorization: Bearer s3cret"}, ip).status, 200);
  EXPECT_EQ(http(port, "GET", "/api/state?token=s3cret", "", {}, ip).status, 200);
  EXPECT_EQ(
      http(port, "GET", "/image/" + truth_[0].image_filename + "?token=s3cret", "", {}, ip).status,
      200);
  const json s = json::parse(read_text(dir() / "session.json"));
  EXPECT_EQ(s["answers"].size(), 0u);  // the refused POST /api/next changed nothing
}

TEST_F(CurioAskTest, OneProcessPerSessionAndResumeMustMatch) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "session.json";
  {
    AskProcess server(base_args(session), dir(), "first");
    ASSERT_TRUE(server.ready()) << server.output();
    AskProcess second(base_args(session), dir(), "second");
    EXPECT_FALSE(second.ready());
    EXPECT_NE(second.output().find("is in use by another curio-ask"), std::string::npos)
        << second.output();
    const json state = http(server.port(), "GET", "/api/state").parsed();
    answer_truthfully(server.port(), state);
    EXPECT_TRUE(fs::exists(dir() / "session.json.lock"));
  }
  // Issue 29: stopped (SIGTERM, as Ctrl-C), it leaves no lock file behind.
  EXPECT_FALSE(fs::exists(dir() / "session.json.lock"));
  std::vector<std::string> other = base_args(session);
  other.insert(other.end(), {"--policy", "random"});
  AskProcess refused(other, dir(), "refused");
  EXPECT_FALSE(refused.ready());
  // The default policy is Ours: learned with the shipped checkpoint.
  EXPECT_NE(refused.output().find("was made with --policy learned"), std::string::npos)
      << refused.output();
  // A session file that does not replay (edited) is refused, never half-used.
  json edited = json::parse(read_text(session));
  edited["answers"][0]["question"] = "What color is the moon?";
  std::ofstream(session) << edited.dump();
  AskProcess broken(base_args(session), dir(), "broken");
  EXPECT_FALSE(broken.ready());
  EXPECT_NE(broken.output().find("does not replay"), std::string::npos) << broken.output();
}

// The same dialog in a terminal, and the same session file: a web server resumes it.
TEST_F(CurioAskTest, TtyThroughAPipeSharesTheSessionFile) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "tty.json";
  const std::string cmd = "printf '1\\n99\\nb\\nl\\nl 0 color red\\nl 0 colour red\\n2\\nn\\n' | " +
                          shell_quote(kAsk) + " --tty --data " + shell_quote(data().string()) +
                          " --schema clevr --session " + shell_quote(session.string());
  const auto r = run_command(cmd, dir() / "tty");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.out.find("image 1 of 30: " + truth_[0].image_filename), std::string::npos) << r.out;
  // The image's path, and what may be typed.
  EXPECT_NE(r.out.find("  file: " + (data() / "images" / truth_[0].image_filename).string()),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(type 1-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" or a reply's name, or n, u, b, l, q; then Enter)"), std::string::npos)
      << r.out;
  // l) a label of the person's own (issue 29): how to type one, one taken, one refused.
  EXPECT_NE(r.out.find("to label an object, type: l OBJECT CONCEPT STATE (e.g. l 0 size small)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  -> labelled: the color of object 0 is red"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'colour' is not a concept of schema 'clevr'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Q1: What"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Q2: What"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'99' is not a reply"), std::string::npos)
      << r.out;  // numbers out of range are words
  EXPECT_NE(r.out.find("  object 0:"), std::string::npos) << r.out;  // b) beliefs
  EXPECT_NE(r.out.find("image 2 of 30: " + truth_[1].image_filename), std::string::npos) << r.out;
  const json saved = json::parse(read_text(session));
  ASSERT_EQ(saved["answers"].size(), 3u);
  EXPECT_EQ(saved["answers"][1]["label"], "red");
  EXPECT_EQ(saved["position"]["image"], 1);
  EXPECT_EQ(saved["position"]["round"], 0);

  AskProcess server(base_args(session), dir(), "web");
  ASSERT_TRUE(server.ready()) << server.output();
  const json state = http(server.port(), "GET", "/api/state").parsed();
  EXPECT_EQ(state["image_index"], 1);
  EXPECT_EQ(state["answers"], 2);
  EXPECT_EQ(state["labels_given"], 1);
}

// A policy given as a .so path, as an experiment's `path:` would.
TEST_F(CurioAskTest, PolicyByPath) {
  REQUIRE_CURIO_ASK();
  const std::string so = CURIO_TEST_PLUGIN_DIR "/libcurio_policy_random.so";
  const fs::path session = dir() / "random.json";
  const auto r =
      run_command("printf '1\\nq\\n' | " + shell_quote(kAsk) + " --tty --data " +
                      shell_quote(data().string()) + " --schema clevr --vision blind --policy " +
                      shell_quote(so) + " --session " + shell_quote(session.string()),
                  dir() / "tty");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.err.find("policy random, vision blind"), std::string::npos) << r.err;
  const json saved = json::parse(read_text(session));
  EXPECT_EQ(saved["config"]["policy"], so);
  EXPECT_EQ(saved["answers"].size(), 1u);
}

// Photos with boxes and no labels at all: curio-ask needs no ground truth, and what the
// person says becomes a dataset.
TEST_F(CurioAskTest, UnlabelledPhotosBecomeADataset) {
  REQUIRE_CURIO_ASK();
  const fs::path photos = dir() / "photos";
  fs::create_directories(photos / "images");
  json scenes = json::array();
  for (int i = 0; i < 2; ++i) {
    const curio::Scene& s = truth_[i];
    fs::copy_file(data() / "images" / s.image_filename, photos / "images" / s.image_filename);
    json objects = json::array();
    for (const auto& o : s.objects)
      objects.push_back({{"bbox", {o.box.x1, o.box.y1, o.box.x2, o.box.y2}}});
    scenes.push_back(
        {{"image_filename", s.image_filename}, {"image_index", i}, {"objects", objects}});
  }
  std::ofstream(photos / "scenes.json") << json{{"scenes", scenes}}.dump();
  const fs::path session = dir() / "photos.json", labels = dir() / "photo-labels.json";

  // The person always picks the first state, until the agent knows everything; the budget
  // of 40 questions is more than the 4 x 10 entries of an image.
  std::string input;
  for (int i = 0; i < 2; ++i) input += std::string(40, '1') + "n";
  std::string lines;
  for (char c : input) lines += std::string(1, c) + "\\n";
  const auto r = run_command(
      "printf '" + lines + "' | " + shell_quote(kAsk) + " --tty --data " +
          shell_quote(photos.string()) + " --schema clevr --vision blind --rounds 40 --session " +
          shell_quote(session.string()) + " --export-labels " + shell_quote(labels.string()),
      dir() / "tty");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.out.find("All 2 images are done"), std::string::npos) << r.out;
  const json saved = json::parse(read_text(session));
  const size_t entries = 4 * (truth_[0].objects.size() + truth_[1].objects.size());
  EXPECT_EQ(saved["answers"].size(), entries);  // one answer per entry: blind f_v never fires
  EXPECT_EQ(saved["position"]["done"], true);
  const json exported = json::parse(read_text(labels));
  ASSERT_EQ(exported["images"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(exported["images"][i]["objects"].size(), truth_[i].objects.size());
    for (const auto& o : exported["images"][i]["objects"])
      EXPECT_EQ(
          o["labels"],
          (json{{"size", "small"}, {"color", "gray"}, {"material", "rubber"}, {"shape", "cube"}}));
  }
  const auto import =
      run_command(kBin + "/curio-data import-boxes --labels " + shell_quote(labels.string()) +
                      " --images " + shell_quote((photos / "images").string()) +
                      " --schema clevr --out " + shell_quote((dir() / "labelled").string()),
                  dir() / "import-labels");
  EXPECT_EQ(import.exit_code, 0) << import.all();
}

// ---- any policy, with its parameters --------------------------------------------------------

/// curio-ask in a terminal with `args`, one reply and quit; its result.
curio::testing::ToolResult ask_once(const fs::path& scratch, const std::string& args,
                                    const std::string& name) {
  return run_command("printf '1\\nq\\n' | " + shell_quote(kAsk) + " --tty " + args, scratch / name);
}

// The default policy is Ours, and `--policy learned` needs no checkpoint: the shipped one.
TEST_F(CurioAskTest, LearnedPolicyUsesTheShippedCheckpoint) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "ours.json";
  const std::string common =
      "--data " + shell_quote(data().string()) + " --schema clevr --vision blind --session ";
  for (const std::string policy : {"", " --policy learned"}) {
    fs::remove(session);
    const auto r = ask_once(dir(), common + shell_quote(session.string()) + policy,
                            "ours" + std::to_string(policy.size()));
    ASSERT_EQ(r.exit_code, 0) << r.all();
    EXPECT_NE(r.err.find("shipped checkpoint"), std::string::npos) << r.err;
    const json saved = json::parse(read_text(session));
    EXPECT_EQ(saved["config"]["policy"], "learned");
    const std::string ckpt = saved["config"]["params"]["checkpoint"];
    EXPECT_TRUE(fs::path(ckpt).is_absolute()) << ckpt;
    EXPECT_EQ(fs::path(ckpt).filename(), "learned.ckpt");
    EXPECT_EQ(saved["answers"].size(), 1u);
  }
}

// --param sets one param of the policy, validated as an experiment's; the session keeps it,
// and a resume with another value is refused.
TEST_F(CurioAskTest, ParamsAreValidatedKeptAndMustMatchOnResume) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "params.json";
  const std::string common = "--data " + shell_quote(data().string()) +
                             " --schema clevr --vision blind --session " +
                             shell_quote(session.string()) + " --policy entropy";
  const auto r = ask_once(dir(), common + " --param skip_refused=true", "set");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  json saved = json::parse(read_text(session));
  EXPECT_EQ(saved["config"]["params"], (json{{"skip_refused", "true"}}));
  EXPECT_EQ(saved["config"]["dialog_end"], "all_known");

  // Left out on resume, the params come from the file; different ones are refused.
  const auto resumed = ask_once(dir(), common, "resume");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.all();
  EXPECT_EQ(json::parse(read_text(session))["answers"].size(), 2u);
  const auto other = ask_once(dir(), common + " --param skip_refused=false", "other");
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("was made with params {\"skip_refused\":\"true\"}"), std::string::npos)
      << other.err;

  // Mistakes are one line each, before any file is made.
  const fs::path fresh = dir() / "fresh.json";
  const std::string fresh_args = "--data " + shell_quote(data().string()) +
                                 " --schema clevr --vision blind --session " +
                                 shell_quote(fresh.string()) + " --policy entropy";
  for (const auto& [param, message] :
       std::vector<std::pair<std::string, std::string>>{{"nope=1", "unknown key 'nope'"},
                                                        {"skip_refused=maybe", "skip_refused"},
                                                        {"skip_refused", "expected KEY=VALUE"}}) {
    const auto bad = ask_once(dir(), fresh_args + " --param " + param, "bad");
    EXPECT_EQ(bad.exit_code, 1) << param << ": " << bad.all();
    EXPECT_NE(bad.err.find(message), std::string::npos) << param << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    EXPECT_FALSE(fs::exists(fresh)) << param;
  }

  // A session file from before params and dialog_end were kept resumes as one without.
  const fs::path old_session = dir() / "old.json";
  const std::string old_args = "--data " + shell_quote(data().string()) +
                               " --schema clevr --vision blind --session " +
                               shell_quote(old_session.string());
  ASSERT_EQ(ask_once(dir(), old_args + " --policy entropy", "old1").exit_code, 0);
  saved = json::parse(read_text(old_session));
  for (const char* key : {"params", "vision_params", "dialog_end"}) saved["config"].erase(key);
  std::ofstream(old_session) << saved.dump();
  const auto old = ask_once(dir(), old_args, "old2");
  EXPECT_EQ(old.exit_code, 0) << old.all();
  EXPECT_EQ(json::parse(read_text(old_session))["answers"].size(), 2u);
}

// --experiment FILE --policy LABEL: the slot of that label with its params, and the
// experiment's vision, rounds and dialog end.
TEST_F(CurioAskTest, PolicyFromAnExperiment) {
  REQUIRE_CURIO_ASK();
  const fs::path exp_dir = dir() / "exp";
  fs::create_directories(exp_dir / "ckpt");
  fs::copy_file(fs::path(CURIO_TEST_SOURCE_DIR) / "experiments/checkpoints/learned.ckpt",
                exp_dir / "ckpt/mine.ckpt");
  const fs::path experiment = exp_dir / "ask.yaml";
  std::ofstream(experiment)
      << "schema_version: 1\nexperiment: ask_test\n"
         "datasets:\n  d: {path: "
      << data().string()
      << ", schema: clevr}\n"
         "evaluate: [d]\n"
         "protocol: {folds: 1, images_per_fold: 30, rounds: 7, recall_at: [5], dialog_end: "
         "all_confirmed}\n"
         "vision: {type: blind}\noracle: {type: clevr}\n"
         "policies:\n"
         "  - {label: Careful, type: entropy, params: {skip_refused: true}}\n"
         "  - {label: Mine, type: learned, params: {checkpoint: ckpt/mine.ckpt}}\n";
  const std::string common = "--data " + shell_quote(data().string()) +
                             " --schema clevr --experiment " + shell_quote(experiment.string()) +
                             " --session ";
  const fs::path careful = dir() / "careful.json";
  auto r = ask_once(dir(), common + shell_quote(careful.string()) + " --policy Careful", "careful");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  json saved = json::parse(read_text(careful));
  EXPECT_EQ(saved["config"]["policy"], "entropy");
  EXPECT_EQ(saved["config"]["params"], (json{{"skip_refused", "true"}}));
  EXPECT_EQ(saved["config"]["vision"], "blind");
  EXPECT_EQ(saved["config"]["rounds"], 7);
  EXPECT_EQ(saved["config"]["dialog_end"], "all_confirmed");
  // Resuming without the experiment takes everything from the file.
  r = ask_once(dir(),
               "--data " + shell_quote(data().string()) + " --schema clevr --session " +
                   shell_quote(careful.string()),
               "careful-resume");
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_EQ(json::parse(read_text(careful))["answers"].size(), 2u);
  // --schema left out: the experiment's dataset at --data names it.
  r = ask_once(dir(),
               "--data " + shell_quote(data().string()) + " --experiment " +
                   shell_quote(experiment.string()) + " --policy Careful --session " +
                   shell_quote((dir() / "schemaless.json").string()),
               "schemaless");
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_EQ(json::parse(read_text(dir() / "schemaless.json"))["dataset"]["schema"], "clevr");
  // Issue 29: an experiment whose first evaluated dataset is generated (no path) crashed
  // with "cannot make absolute path". --data's scenes.json names the schema instead.
  const fs::path generated = exp_dir / "generated.yaml";
  std::ofstream(generated) << "schema_version: 1\nexperiment: gen\n"
                              "datasets:\n  g: {generate: {split: standard, subset: val}}\n"
                              "evaluate: [g]\nvision: {type: blind}\noracle: {type: clevr}\n"
                              "policies:\n  - {label: Random, type: random}\n";
  r = ask_once(dir(),
               "--data " + shell_quote(data().string()) + " --experiment " +
                   shell_quote(generated.string()) + " --policy Random --session " +
                   shell_quote((dir() / "generated.json").string()),
               "generated");
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_EQ(json::parse(read_text(dir() / "generated.json"))["dataset"]["schema"], "clevr");
  // A --data that is not a dataset is one line saying so, nothing written.
  r = ask_once(dir(),
               "--data " + shell_quote((dir() / "nowhere").string()) + " --experiment " +
                   shell_quote(generated.string()) + " --policy Random --session " +
                   shell_quote((dir() / "nowhere.json").string()),
               "nowhere");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is '" + (dir() / "nowhere").string() + "' a curio dataset directory?"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir() / "nowhere.json"));
  // --param over the slot's params, and a relative checkpoint from the experiment's folder.
  const fs::path mine = dir() / "mine.json";
  r = ask_once(
      dir(), common + shell_quote(mine.string()) + " --policy Mine --param epsilon=0.2 --rounds 3",
      "mine");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  saved = json::parse(read_text(mine));
  EXPECT_EQ(saved["config"]["policy"], "learned");
  EXPECT_EQ(saved["config"]["params"],
            (json{{"checkpoint", (exp_dir / "ckpt/mine.ckpt").string()}, {"epsilon", "0.2"}}));
  EXPECT_EQ(saved["config"]["rounds"], 3);
  // A label the experiment lacks is one line naming its labels.
  r = ask_once(dir(), common + shell_quote((dir() / "none.json").string()) + " --policy Ours",
               "none");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no policy labelled 'Ours'; its labels: 'Careful', 'Mine'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir() / "none.json"));
}

// ---- undo ------------------------------------------------------------------------------------

// POST /api/undo takes back the last reply: the state is the one before it, beliefs and
// visual guesses included (across a "next image", whose training is undone too), and the
// session file has one reply fewer. Anything but the last reply is 409.
TEST_F(CurioAskTest, UndoTakesBackTheLastReplyExactly) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "undo.json";
  std::vector<std::string> args = base_args(session);
  args.insert(args.end(), {"--policy", "entropy"});
  AskProcess server(args, dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  const int port = server.port();
  auto undo = [&](const json& id) {
    return http(port, "POST", "/api/undo", json{{"question_id", id}}.dump(), kJson);
  };
  auto replies = [&] { return json::parse(read_text(session))["answers"].size(); };

  const json start = http(port, "GET", "/api/state").parsed();
  EXPECT_EQ(undo(0).status, 409);  // nothing to undo yet
  const json one = answer_truthfully(port, start);
  ASSERT_EQ(replies(), 1u);
  Http r = undo(one["last"]["id"]);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.parsed(), start);
  EXPECT_EQ(http(port, "GET", "/api/state").parsed(), start);
  EXPECT_EQ(replies(), 0u);

  // Two replies: only the second can be undone, and only once.
  const json first = answer_truthfully(port, start);
  const json second = answer_truthfully(port, first);
  EXPECT_EQ(undo(first["last"]["id"]).status, 409);
  EXPECT_EQ(undo(second["last"]["id"].get<int>() + 1).status, 409);
  r = undo(second["last"]["id"]);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.parsed(), first);
  EXPECT_EQ(undo(second["last"]["id"]).status, 409);  // resent
  EXPECT_EQ(replies(), 1u);
  EXPECT_EQ(http(port, "POST", "/api/undo", "{}", kJson).status, 400);

  // Across the next image: back on image 0, its visual training undone.
  json state = first;
  for (int i = 0; i < 40 && state["image_index"] == 0; ++i) {
    if (state["question"].is_object()) {
      state = answer_truthfully(port, state);
      continue;
    }
    const json before_next = state;
    state = http(port, "POST", "/api/next", json{{"image", 0}}.dump(), kJson).parsed();
    ASSERT_EQ(state["image_index"], 1);
    const json last_reply = json::parse(read_text(session))["answers"].back();
    const size_t n = replies();
    r = undo(before_next["last"]["id"]);
    ASSERT_EQ(r.status, 200) << r.body;
    const json back = r.parsed();
    EXPECT_EQ(back["image_index"], 0);
    EXPECT_EQ(back["round"], before_next["round"].get<int>() - 1);
    EXPECT_EQ(replies(), n - 1);
    // Answering the same again gives the state before "next image", exactly.
    const Http again =
        http(port, "POST", "/api/answer",
             json{{"question_id", back["question"]["id"]}, {"answer", last_reply["answer"]}}.dump(),
             kJson);
    ASSERT_EQ(again.status, 200) << again.body;
    EXPECT_EQ(again.parsed(), before_next);
    break;
  }
}

// Issue 29: a labeller corrects the agent. POST /api/label sets any attribute of an object
// (a belief f_v got wrong, or one not known yet): the memory holds it as the person's label
// (source "label"), it uses no question, the session file and the labels file record it,
// an undo takes it back exactly, a restart replays it, and the visual system trains on it.
TEST_F(CurioAskTest, ALabellerCorrectsABeliefAndTheAgentKeepsAndLearnsIt) {
  REQUIRE_CURIO_ASK();
  const fs::path session = dir() / "labels.json";
  std::vector<std::string> args = base_args(session);
  args.insert(args.end(),
              {"--policy", "entropy", "--export-labels", (dir() / "labels-out.json").string()});
  auto label = [&](int port, const json& body) {
    return http(port, "POST", "/api/label", body.dump(), kJson);
  };
  json start, labelled;
  {
    AskProcess server(args, dir(), "server");
    ASSERT_TRUE(server.ready()) << server.output();
    const int port = server.port();
    start = http(port, "GET", "/api/state").parsed();
    ASSERT_TRUE(start["question"].is_object());
    const curio::Scene& truth = truth_[0];
    // The object the pending question is not about, and a state of color the agent does not
    // hold for it: a correction, whatever f_v said.
    const int object = start["question"]["target"] == 0 ? 1 : 0;
    const json& believed = start["beliefs"][object]["concepts"][1];
    ASSERT_EQ(believed["concept"], "color");
    const std::string right = truth.schema->concepts[1].states[truth.objects[object].states[1]];
    std::string other = right == "red" ? "blue" : "red";
    if (believed["state"] == other) other = right;

    // Refused, changing nothing: another image, an object, concept or state it does not have.
    EXPECT_EQ(
        label(port, {{"image", 1}, {"object", object}, {"concept", "color"}, {"state", "red"}})
            .status,
        409);
    EXPECT_EQ(
        label(port, {{"image", 0}, {"object", 99}, {"concept", "color"}, {"state", "red"}}).status,
        400);
    const Http bad_concept =
        label(port, {{"image", 0}, {"object", object}, {"concept", "colour"}, {"state", "red"}});
    EXPECT_EQ(bad_concept.status, 400);
    EXPECT_NE(bad_concept.body.find("expected one of: size, color, material, shape"),
              std::string::npos)
        << bad_concept.body;
    EXPECT_EQ(
        label(port, {{"image", 0}, {"object", object}, {"concept", "color"}, {"state", "pink"}})
            .status,
        400);
    EXPECT_EQ(label(port, {{"image", 0}, {"object", object}, {"concept", "color"}}).status, 400);
    EXPECT_EQ(http(port, "GET", "/api/state").parsed(), start);

    Http r =
        label(port, {{"image", 0}, {"object", object}, {"concept", "color"}, {"state", other}});
    ASSERT_EQ(r.status, 200) << r.body;
    labelled = r.parsed();
    const json& now = labelled["beliefs"][object]["concepts"][1];
    EXPECT_EQ(now["state"], other);
    EXPECT_EQ(now["source"], "label");
    EXPECT_EQ(labelled["question"], start["question"]);  // the question waits on, no round used
    EXPECT_EQ(labelled["round"], start["round"]);
    EXPECT_EQ(labelled["answers"], 0);
    EXPECT_EQ(labelled["labels_given"], 1);
    EXPECT_TRUE(labelled["undo_id"].is_null());
    EXPECT_EQ(labelled["undo_label"], 0);
    EXPECT_EQ(labelled["last_label"]["state"], other);
    // Sent twice (a double click, a retry): taken once.
    r = label(port, {{"image", 0}, {"object", object}, {"concept", "color"}, {"state", other}});
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.parsed(), labelled);
    const json recorded = json::parse(read_text(session))["answers"];
    ASSERT_EQ(recorded.size(), 1u);
    EXPECT_EQ(recorded[0], (json{{"image", 0},
                                 {"round", 0},
                                 {"object", object},
                                 {"concept", "color"},
                                 {"label", other}}));
    const json so_far = http(port, "GET", "/api/labels").parsed();
    EXPECT_EQ(so_far["incomplete"][0]["objects"][0]["labels"], (json{{"color", other}}))
        << so_far.dump();

    // Undo: the question's id is not the last reply; the label's is, once.
    EXPECT_EQ(http(port, "POST", "/api/undo", json{{"question_id", 0}}.dump(), kJson).status, 409);
    EXPECT_EQ(
        http(port, "POST", "/api/undo", json{{"question_id", 0}, {"label_id", 0}}.dump(), kJson)
            .status,
        400);
    r = http(port, "POST", "/api/undo", json{{"label_id", 0}}.dump(), kJson);
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.parsed(), start);
    EXPECT_EQ(http(port, "POST", "/api/undo", json{{"label_id", 0}}.dump(), kJson).status, 409);
    // Corrected to the truth this time, then every concept of the object: a whole label.
    for (size_t a = 0; a < truth.schema->concepts.size(); ++a) {
      const auto& c = truth.schema->concepts[a];
      r = label(port, {{"image", 0},
                       {"object", object},
                       {"concept", c.name},
                       {"state", c.states[truth.objects[object].states[a]]}});
      ASSERT_EQ(r.status, 200) << r.body;
    }
    labelled = answer_truthfully(port, r.parsed());  // answers and labels mix
    EXPECT_EQ(labelled["undo_id"], start["question"]["id"]);
    EXPECT_TRUE(labelled["undo_label"].is_null());
    EXPECT_EQ(labelled["labels_given"], 4);
    r = http(port, "POST", "/api/next", json{{"image", 0}}.dump(), kJson);
    ASSERT_EQ(r.status, 200) << r.body;
    const json after = r.parsed();
    EXPECT_GE(after["trained"]["labels"].get<int>(), 4);
    // The visual system counted the labels as labels of their concepts.
    for (const auto& l : after["labels"]) EXPECT_GE(l["have"].get<int>(), 1) << l.dump();
    labelled = after;
  }
  // A restart replays the labels to the same state; the labels file has the whole object.
  AskProcess again(args, dir(), "again");
  ASSERT_TRUE(again.ready()) << again.output();
  EXPECT_EQ(http(again.port(), "GET", "/api/state").parsed(), labelled);
  const json exported = http(again.port(), "GET", "/api/labels").parsed();
  ASSERT_FALSE(exported["images"].empty()) << exported.dump();
  EXPECT_EQ(exported["images"][0]["objects"][0]["labels"].size(), 4u);
}

// GET /api/labels shows every answer given, the current image's too: objects not answered
// about every concept are listed under "incomplete" with what was said of them.
TEST_F(CurioAskTest, LabelsSoFarShowEveryAnswer) {
  REQUIRE_CURIO_ASK();
  std::vector<std::string> args = base_args(dir() / "labels.json");
  args.insert(args.end(), {"--policy", "entropy"});
  AskProcess server(args, dir(), "server");
  ASSERT_TRUE(server.ready()) << server.output();
  json state = http(server.port(), "GET", "/api/state").parsed();
  std::map<int, json> said;  // object -> concept -> state, as answered
  for (int i = 0; i < 3; ++i) {
    const json q = state["question"];
    state = answer_truthfully(server.port(), state);
    const std::string reply = state["last"]["answer"];
    if (reply != "ambiguous_question" && reply != "invalid_question")
      said[q["target"].get<int>()][q["concept"].get<std::string>()] = reply;
  }
  ASSERT_FALSE(said.empty());
  const json labels = http(server.port(), "GET", "/api/labels").parsed();
  EXPECT_EQ(labels["images"], json::array());  // no object is answered whole yet
  ASSERT_EQ(labels["incomplete"].size(), 1u) << labels.dump();
  EXPECT_EQ(labels["incomplete"][0]["file"], truth_[0].image_filename);
  std::map<int, json> shown;
  for (const auto& o : labels["incomplete"][0]["objects"])
    shown[o["object"].get<int>()] = o["labels"];
  EXPECT_EQ(shown, said);
}

}  // namespace
