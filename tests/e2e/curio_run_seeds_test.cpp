// SPDX-License-Identifier: MIT
// End to end: `seeds: [5, 9]` runs the whole protocol per seed into seed_<s>/ directories;
// each seed's folds are those of a one-seed run, and the summary spans seeds x folds.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;
using curio::testing::shell_quote;

TEST(CurioRunSeeds, OneRunPerSeedSummarisedTogether) {
  const fs::path root =
      fs::temp_directory_path() / ("curio_seeds_test_" + std::to_string(::getpid()));
  fs::create_directories(root);
  ::setenv("CURIO_CACHE_DIR", (root / "cache").c_str(), 1);
  auto run = [&](const std::string& out, const std::string& extra) {
    return curio::testing::run_command(
        std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
            shell_quote(std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml") +
            " --quiet --set datasets.tiny.path=" + shell_quote((root / "data").string()) +
            " --set output_dir=" + shell_quote((root / out).string()) + extra,
        root / "io");
  };
  ASSERT_EQ(run("one", "").exit_code, 0);  // tiny.yaml's seed is 5
  const auto two = run("two", " --set 'seeds=[5, 9]'");
  ASSERT_EQ(two.exit_code, 0) << two.all();
  for (const char* f :
       {"random/tiny/fold_00.csv", "entropy_context/tiny/fold_01_recognition.csv"}) {
    const fs::path p(f);
    EXPECT_EQ(read_text(root / "two/tiny" / p.parent_path() / "seed_5" / p.filename()),
              read_text(root / "one/tiny" / p))
        << f;
  }
  EXPECT_NE(read_text(root / "two/tiny/random/tiny/seed_9/fold_00.csv"),
            read_text(root / "two/tiny/random/tiny/seed_5/fold_00.csv"));
  const auto summary = nlohmann::json::parse(read_text(root / "two/tiny/summary.json"));
  EXPECT_EQ(summary["results"][0]["n"], 4);
  EXPECT_EQ(summary["results"][0]["folds"], nlohmann::json::parse("[0, 1, 2, 3]"));
  EXPECT_EQ(summary["comparisons"][0]["n"], 4) << "pairs are (seed, fold) units";
  EXPECT_TRUE(fs::exists(root / "two/tiny/report.html"));
  const auto dup = run("dup", " --set 'seeds=[5, 5]'");
  EXPECT_EQ(dup.exit_code, 1);
  EXPECT_NE(dup.all().find("seed 5 is listed twice"), std::string::npos) << dup.all();
  fs::remove_all(root);
}

}  // namespace
