// SPDX-License-Identifier: MIT
// End to end: curio-run --shard I/N on separate directories, joined by curio-report
// --merge, gives the bytes of one unsharded run; shards of another configuration are refused.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;
using curio::testing::shell_quote;

class CurioRunShards : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_shards_test_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static curio::testing::ToolResult tool(const std::string& t, const std::string& args) {
    return curio::testing::run_command(std::string(CURIO_TEST_BIN_DIR) + "/" + t + " " + args,
                                       root_ / "io");
  }
  static std::string run_args(const std::string& out, const std::string& extra = "") {
    return shell_quote(std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml") +
           " --quiet --set datasets.tiny.path=" + shell_quote((root_ / "data").string()) +
           " --set output_dir=" + shell_quote((root_ / out).string()) + extra;
  }
  static fs::path root_;
};
fs::path CurioRunShards::root_;

TEST_F(CurioRunShards, ShardsMergeToTheBytesOfOneRun) {
  ASSERT_EQ(tool("curio-run", run_args("whole")).exit_code, 0);
  for (int i = 0; i < 3; ++i) {
    const auto r = tool("curio-run",
                        run_args("s" + std::to_string(i), " --shard " + std::to_string(i) + "/3"));
    ASSERT_EQ(r.exit_code, 0) << r.all();
    EXPECT_FALSE(fs::exists(root_ / ("s" + std::to_string(i)) / "tiny" / "summary.json"));
  }
  // 4 units over 3 shards: shard 0 has units 0 and 3.
  EXPECT_TRUE(fs::exists(root_ / "s0/tiny/random/tiny/fold_00.csv"));
  EXPECT_TRUE(fs::exists(root_ / "s0/tiny/entropy_context/tiny/fold_01.csv"));
  EXPECT_FALSE(fs::exists(root_ / "s0/tiny/random/tiny/fold_01.csv"));
  const auto m = tool("curio-report", shell_quote((root_ / "merged").string()) + " --merge " +
                                          shell_quote((root_ / "s2/tiny").string()) + " " +
                                          shell_quote((root_ / "s0/tiny").string()) + " " +
                                          shell_quote((root_ / "s1/tiny").string()));
  ASSERT_EQ(m.exit_code, 0) << m.all();
  for (const char* f : {"summary.json", "table.md", "table.tex", "random/tiny/fold_01.csv",
                        "entropy_context/tiny/fold_00_recognition.csv"})
    EXPECT_EQ(read_text(root_ / "merged" / f), read_text(root_ / "whole/tiny" / f)) << f;
}

TEST_F(CurioRunShards, MixedConfigurationsAndMissingShardsAreRefused) {
  ASSERT_EQ(tool("curio-run", run_args("a0", " --shard 0/2")).exit_code, 0);
  ASSERT_EQ(tool("curio-run", run_args("b1", " --shard 1/2 --set seed=7")).exit_code, 0);
  const auto mixed = tool("curio-report", shell_quote((root_ / "mixed").string()) + " --merge " +
                                              shell_quote((root_ / "a0/tiny").string()) + " " +
                                              shell_quote((root_ / "b1/tiny").string()));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.all().find("ran another configuration"), std::string::npos) << mixed.all();
  EXPECT_FALSE(fs::exists(root_ / "mixed"));
  const auto missing = tool("curio-report", shell_quote((root_ / "half").string()) + " --merge " +
                                                shell_quote((root_ / "a0/tiny").string()));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.all().find("shard 1/2 is missing"), std::string::npos) << missing.all();
  const auto bad = tool("curio-run", run_args("x", " --shard 2/2"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.all().find("expected I/N with 0 <= I < N"), std::string::npos) << bad.all();
}

}  // namespace
