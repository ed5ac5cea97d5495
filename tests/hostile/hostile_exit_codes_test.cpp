// SPDX-License-Identifier: MIT
// One exit-code table for every tool (docs/cli.md): 0 done, 1 bad input, 2 usage error,
// 3 a run that went through with failed units, 128 + the signal when interrupted.
#include <filesystem>

#include <gtest/gtest.h>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;

const char* const kTools[] = {"curio-run",  "curio-train",  "curio-report", "curio-ask",
                              "curio-data", "curio-oracle", "curio-vision", "curio-bench"};

class ExitCodes : public ::testing::Test {
 protected:
  void SetUp() override { root_ = curio::testing::suite_root("exit_codes"); }
  void TearDown() override { fs::remove_all(root_); }
  std::string tiny(const std::string& name) const {
    return q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
           " --quiet --set datasets.tiny.path=" + q(root_ / "data") +
           " --set output_dir=" + q(root_ / name);
  }
  fs::path root_;
};

TEST_F(ExitCodes, AUsageErrorIsTwoInEveryTool) {
  for (const char* tool : kTools) {
    const auto r = curio::testing::run_tool(tool, "--no-such-option", root_);
    EXPECT_EQ(r.code, 2) << tool << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(tool) + ": "), std::string::npos) << tool << ": " << r.out;
    EXPECT_NE(r.out.find("(see " + std::string(tool) + " --help)"), std::string::npos)
        << tool << ": " << r.out;
  }
  // A value the option refuses is a usage error too.
  EXPECT_EQ(curio::testing::run_tool("curio-ask", "--seed -1 --tty", root_).code, 2);
  EXPECT_EQ(curio::testing::run_tool("curio-run", "", root_).code, 2) << "no experiment file";
}

TEST_F(ExitCodes, BadInputIsOne) {
  const std::pair<const char*, std::string> cases[] = {
      {"curio-run", "/nonexistent/exp.yaml"},
      {"curio-train", "/nonexistent/exp.yaml"},
      {"curio-report", "/nonexistent/results"},
      {"curio-data", "import-clevr --scenes /nonexistent.json --images . --out " + q(root_ / "x")},
  };
  for (const auto& [tool, args] : cases) {
    const auto r = curio::testing::run_tool(tool, args, root_);
    EXPECT_EQ(r.code, 1) << tool << ": " << r.out;
  }
}

TEST_F(ExitCodes, FailedFoldsAreThree) {
  const auto all =
      curio::testing::run_tool("curio-run",
                               tiny("all") + " --set 'policies=[{label: Broken, path: " +
                                   std::string(FIXTURE_THROWS_IN_CHOOSE) + "}]'",
                               root_);
  EXPECT_EQ(all.code, 3) << all.out;
  const auto some = curio::testing::run_tool(
      "curio-run",
      tiny("some") + " --set 'policies=[{label: Random, type: random}, {label: Broken, path: " +
          std::string(FIXTURE_THROWS_IN_CHOOSE) + "}]'",
      root_);
  EXPECT_EQ(some.code, 3) << some.out;
  EXPECT_NE(some.out.find("2 fold(s) failed"), std::string::npos) << some.out;
}

// Stopped by a signal: 128 + the signal and a line saying how to continue (what --resume
// then does is HostileRun.ResumeAfterAKilledRunWritesTheSameBytes's concern).
TEST_F(ExitCodes, AnInterruptedRunExitsWith128PlusTheSignal) {
  for (const auto& [signal, code] : {std::pair<const char*, int>{"INT", 130}, {"TERM", 143}}) {
    const std::string name = std::string("int_") + signal;
    const std::string run =
        std::string(CURIO_TEST_BIN_DIR) + "/curio-run " + tiny(name) +
        " --set protocol.rounds=10000 --set protocol.dialog_end=budget --threads 1";
    // The run renders its data and starts its folds, then gets the signal.
    const auto r = curio::testing::run_command(
        "sh -c " +
            q(run + " & pid=$!; sleep 2; kill -" + signal + " $pid; wait $pid; echo status=$?"),
        root_ / ".io");
    EXPECT_NE(r.all().find("status=" + std::to_string(code)), std::string::npos) << r.all();
    EXPECT_NE(r.all().find("curio-run: interrupted; what is written is whole: run the same "
                           "command with --resume to continue"),
              std::string::npos)
        << r.all();
  }
}

}  // namespace
