// SPDX-License-Identifier: MIT
// Unit under test: the curio-bench tool, run as a separate process in its quick mode. What is
// checked is the output's shape (one JSON object per line, the reference's field names, a
// figure for every workload asked for), never a timing: speed is measured by running the
// tool, not by tests.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {

const std::string kTool = std::string(CURIO_TEST_BIN_DIR) + "/curio-bench";

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));  // throws on a bad line
  return out;
}

TEST(CurioBenchTest, QuickRunPrintsEveryWorkloadInTheReferencesFields) {
  curio::testing::ScratchDir dir("curio_bench");
  const auto r = curio::testing::run_command(
      kTool + " --quick --K 5 --N 40 --max-other 100 --rounds-D 200", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const std::vector<nlohmann::json> lines = json_lines(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0]["bench"], "env");
  for (const char* key : {"compiler", "cxx_flags", "eigen_simd", "cpu", "commit"})
    EXPECT_TRUE(lines[0].contains(key)) << key;
  std::multiset<std::string> seen;
  for (size_t i = 1; i < lines.size(); ++i) {
    const nlohmann::json& j = lines[i];
    const std::string b = j["bench"];
    seen.insert(b + (j.contains("arch") ? ":" + j["arch"].get<std::string>() : ""));
    EXPECT_EQ(j["threads"], 1);
    const char* figure = b == "A"   ? "policy_ms_per_round"
                         : b == "B" ? "update_ms_per_round"
                         : b == "C" ? "ms_per_50_steps"
                                    : "rounds_per_s";
    ASSERT_TRUE(j.contains(figure)) << j.dump();
    EXPECT_GT(j[figure].get<double>(), 0.0) << j.dump();
    if (b == "A" || b == "B" || b == "D") {
      EXPECT_EQ(j["K"], 5);
    }
    if (b == "C") {
      EXPECT_EQ(j["N"], 40);
    }
  }
  for (const char* want : {"A:paper", "A:curio", "B:paper", "B:curio", "D"})
    EXPECT_EQ(seen.count(want), 1u) << want;
  EXPECT_EQ(seen.count("C"), 2u);  // double and float products
}

TEST(CurioBenchTest, TheEnginesWholeRoundRunsOnlyWhenNamed) {
  // D is the reference's bookkeeping alone; R, only when named, is the engine's whole round
  // (EpisodeDialog: choose, the composed question, the stub Oracle, f_o, observe).
  curio::testing::ScratchDir dir("curio_bench");
  const auto r = curio::testing::run_command(
      kTool + " --bench D R --quick --K 5 --max-other 100 --rounds-D 200", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  std::multiset<std::string> seen;
  for (const nlohmann::json& j : json_lines(r.out)) {
    seen.insert(j["bench"].get<std::string>());
    if (j["bench"] == "R" || j["bench"] == "D") {
      EXPECT_EQ(j["K"], 5) << j.dump();
      EXPECT_GT(j["rounds_per_s"].get<double>(), 0.0) << j.dump();
    }
  }
  EXPECT_EQ(seen.count("D"), 1u);
  EXPECT_EQ(seen.count("R"), 1u);
  const auto bad = curio::testing::run_command(kTool + " --bench Q", dir.path());
  EXPECT_EQ(bad.exit_code, 2) << bad.all();
}

TEST(CurioBenchTest, TheOverSmoothingDiagnosticPlaysRealDialogs) {
  // S on a rendered dataset: greedy dialogs of the paper network through run_episode, with
  // the dataset's own visual system; similarities are cosines, the entropy is normalised.
  curio::testing::ScratchDir dir("curio_bench");
  ::setenv("CURIO_CACHE_DIR", (dir.path() / "cache").c_str(), 1);
  const std::string data = (dir.path() / "data").string();
  const auto gen =
      curio::testing::run_command(std::string(CURIO_TEST_BIN_DIR) +
                                      "/curio-data generate --split standard --subset val "
                                      "--count 4 --width 120 --height 80 --out " +
                                      curio::testing::shell_quote(data),
                                  dir.path());
  ASSERT_EQ(gen.exit_code, 0) << gen.all();
  const auto r =
      curio::testing::run_command(kTool + " --bench S --T 5 --S-images 4 --vision blind --data " +
                                      curio::testing::shell_quote(data),
                                  dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const std::vector<nlohmann::json> lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;  // env, the untrained network with and without self
  for (size_t i = 1; i < lines.size(); ++i) {
    const nlohmann::json& j = lines[i];
    EXPECT_EQ(j["images"], 4) << j.dump();
    EXPECT_EQ(j["vision"], "blind") << j.dump();
    EXPECT_GT(j["n_rounds"].get<int>(), 0) << j.dump();
    for (const char* k : {"cos_lstm", "cos_conv1", "cos_conv2"}) {
      EXPECT_LE(j[k].get<double>(), 1.0 + 1e-9) << k;
      EXPECT_GE(j[k].get<double>(), -1.0 - 1e-9) << k;
    }
    EXPECT_GT(j["target_entropy"].get<double>(), 0.0);
    EXPECT_LE(j["target_entropy"].get<double>(), 1.0 + 1e-9);
  }
}

TEST(CurioBenchTest, HelpAndBadArguments) {
  curio::testing::ScratchDir dir("curio_bench");
  const auto help = curio::testing::run_command(kTool + " --help", dir.path());
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--bench"), std::string::npos);
  // With no argument at all it explains itself instead of starting minutes of work.
  const auto bare = curio::testing::run_command(kTool, dir.path());
  EXPECT_EQ(bare.exit_code, 0);
  EXPECT_NE(bare.out.find("--bench"), std::string::npos) << bare.out;
  EXPECT_EQ(bare.out.find("\"bench\":\"env\""), std::string::npos) << "it must not run";
  const auto bad = curio::testing::run_command(kTool + " --bench E", dir.path());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("E"), std::string::npos) << bad.err;
}

}  // namespace
