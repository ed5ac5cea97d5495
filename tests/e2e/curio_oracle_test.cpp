// SPDX-License-Identifier: MIT
// Unit under test: the curio-oracle tool, run as a separate process on the real CLEVR files in
// data/.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "support/tool_runner.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(CURIO_TEST_BIN_DIR) + "/curio-oracle";
const std::string kData = std::string(CURIO_TEST_DATA_DIR) + "/clevr-questions";

std::string slurp(const fs::path& p) { return curio::testing::read_text(p); }

std::string quote(const std::string& s) { return curio::testing::shell_quote(s); }

class CurioOracleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kTool)) << kTool << " is not built";
    dir_ = fs::temp_directory_path() /
           ("curio_oracle_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  using Result = curio::testing::ToolResult;

  /// Runs the tool with `args` (already shell-quoted), capturing stdout and stderr.
  Result run(const std::string& args) {
    return curio::testing::run_command(quote(kTool) + " " + args, dir_);
  }

  fs::path dir_;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST_F(CurioOracleTest, AnswersEveryQuestionLikeTheFile) {
  const fs::path out = dir_ / "answers.jsonl";
  const Result r =
      run("--scenes " + quote(kData + "/val_scenes.json") + " --questions " +
          quote(kData + "/val_zero_hop_questions.json") + " --out " + quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");  // with --out nothing goes to stdout
  EXPECT_EQ(r.err, "");

  const auto questions =
      nlohmann::json::parse(slurp(kData + "/val_zero_hop_questions.json"))["questions"];
  const std::vector<std::string> lines = lines_of(slurp(out));
  ASSERT_EQ(lines.size(), questions.size());
  ASSERT_EQ(lines.size(), 75u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto line = nlohmann::json::parse(lines[i]);
    ASSERT_EQ(line.size(), 2u) << lines[i];
    EXPECT_EQ(line.at("question_index"), questions[i].at("question_index")) << lines[i];
    EXPECT_EQ(line.at("answer"), questions[i].at("answer")) << lines[i];
  }
  // No temporary file is left beside the output.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path().filename() != "stdout.txt" && e.path().filename() != "stderr.txt") ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(CurioOracleTest, WritesToStdoutWithoutOut) {
  const Result r = run("--scenes " + quote(kData + "/val_scenes.json") + " --questions " +
                       quote(kData + "/val_zero_hop_questions.json") + " --schema clevr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 75u);
  EXPECT_EQ(lines[0], "{\"question_index\": 0, \"answer\": \"3\"}");
}

TEST_F(CurioOracleTest, ReportsFailedUniquesByKind) {
  // Two questions on one scene: the sphere is ambiguous (two), the green one invalid (none).
  std::ofstream(dir_ / "s.json") << R"({"scenes": [{"image_index": 4, "image_filename": "x.png",
    "objects": [
      {"size": "small", "color": "red", "material": "metal", "shape": "sphere", "bbox": [0,0,9,9]},
      {"size": "large", "color": "blue", "material": "rubber", "shape": "sphere",
       "bbox": [20,0,29,9]}]}]})";
  std::ofstream(dir_ / "q.json") << R"({"questions": [
    {"question_index": 10, "image_index": 4, "program": [{"function": "scene"},
      {"function": "filter_shape", "inputs": [0], "value_inputs": ["sphere"]},
      {"function": "unique", "inputs": [1]}, {"function": "query_color", "inputs": [2]}]},
    {"question_index": 11, "image_index": 4, "program": [{"function": "scene"},
      {"function": "filter_color", "inputs": [0], "value_inputs": ["green"]},
      {"function": "unique", "inputs": [1]}, {"function": "query_size", "inputs": [2]}]},
    {"question_index": 12, "image_index": 4, "program": [{"function": "scene"},
      {"function": "leftmost", "inputs": [0]},
      {"function": "unique", "inputs": [1]}, {"function": "query_color", "inputs": [2]}]}]})";
  const Result r = run("--scenes " + quote((dir_ / "s.json").string()) + " --questions " +
                       quote((dir_ / "q.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "{\"question_index\": 10, \"answer\": \"ambiguous_question\"}\n"
            "{\"question_index\": 11, \"answer\": \"invalid_question\"}\n"
            "{\"question_index\": 12, \"answer\": \"red\"}\n");
}

TEST_F(CurioOracleTest, HelpExitsZeroAndPrintsUsage) {
  const Result r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--scenes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--questions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--schema"), std::string::npos) << r.out;
}

TEST_F(CurioOracleTest, MalformedFileGivesExitOneAndALocatedMessage) {
  const fs::path bad = dir_ / "bad.json";
  std::ofstream(bad) << "{\"scenes\": [\n  {\"image_index\": 1,, }\n]}\n";
  const fs::path out = dir_ / "answers.jsonl";
  std::ofstream(out) << "old content\n";
  const Result r =
      run("--scenes " + quote(bad.string()) + " --questions " +
          quote(kData + "/val_zero_hop_questions.json") + " --out " + quote(out.string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("curio-oracle: " + bad.string() + ":2:21: syntax error", 0), 0u) << r.err;
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(slurp(out), "old content\n");  // a failed run leaves --out alone
}

TEST_F(CurioOracleTest, OtherErrorsGiveExitOneAndOneLine) {
  const std::string scenes = quote(kData + "/val_scenes.json");
  // A question whose image is not in the scene file.
  std::ofstream(dir_ / "q.json") << R"({"questions": [{"question_index": 5, "image_index": 999,
    "program": [{"function": "scene"}, {"function": "count", "inputs": [0]}]}]})";
  Result r = run("--scenes " + scenes + " --questions " + quote((dir_ / "q.json").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("question_index 5): no scene with image_index 999"), std::string::npos)
      << r.err;
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  // A malformed program names the question and the node.
  std::ofstream(dir_ / "p.json") << R"({"questions": [{"question_index": 6, "image_index": 1,
    "program": [{"function": "scene"}, {"function": "count", "inputs": [0]},
                {"function": "count", "inputs": [1]}]}]})";
  r = run("--scenes " + scenes + " --questions " + quote((dir_ / "p.json").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("question_index 6): program node 2 (count)"), std::string::npos) << r.err;
  // A missing option and an unknown schema.
  r = run("--scenes " + scenes);
  EXPECT_EQ(r.exit_code, 2);  // a usage error (docs/cli.md)
  EXPECT_EQ(r.err.rfind("curio-oracle: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--questions"), std::string::npos) << r.err;
  r = run("--scenes " + scenes + " --questions " + quote(kData + "/val_zero_hop_questions.json") +
          " --schema nosuchschema");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no schema named 'nosuchschema'"), std::string::npos) << r.err;
  // An unwritable --out.
  r = run("--scenes " + scenes + " --questions " + quote(kData + "/val_zero_hop_questions.json") +
          " --out " + quote((dir_ / "no" / "such" / "dir" / "a.jsonl").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
}

}  // namespace
