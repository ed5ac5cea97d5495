// SPDX-License-Identifier: MIT
// End to end: curio-train on the learned policy (tests/data/experiments/learned_tiny.yaml):
// an interrupted and resumed run ends on the same checkpoint bytes as an uninterrupted one,
// and training measurably improves recall over the untrained network.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;

struct Result {
  int code = 0;
  std::string output;
};

// The tools report on stderr and write their results to files: keep both streams.
Result run(const std::string& tool, const std::string& args) {
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/" + tool + " " + args,
      fs::temp_directory_path() / ("curio_train_test_io_" + std::to_string(::getpid())));
  return {r.exit_code, r.all()};
}

std::string slurp(const fs::path& p) { return curio::testing::read_text(p); }

class CurioTrainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_train_test_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
    // A source tree of the test's own, committed and clean, for the provenance checks.
    source_ = root_ / "src";
    fs::create_directories(source_);
    std::ofstream(source_ / "code.cpp") << "int main() {}\n";
    const std::string git = "git -C " + curio::testing::shell_quote(source_.string()) + " ";
    ASSERT_EQ(
        std::system((git + "init -q && " + git + "-c user.name=t -c user.email=t@t add . && " +
                     git + "-c user.name=t -c user.email=t@t commit -qm init")
                        .c_str()),
        0);
    ::setenv("CURIO_SOURCE_TREE", source_.c_str(), 1);
  }
  static std::string head() {
    return curio::testing::run_command(
               "git -C " + curio::testing::shell_quote(source_.string()) + " rev-parse HEAD",
               root_ / "io")
        .out.substr(0, 40);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string file() {
    return std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/learned_tiny.yaml";
  }
  // Datasets are shared by every run (rendered once); outputs and checkpoint per name.
  static std::string common(const std::string& name, int episodes) {
    const std::string ckpt = (root_ / (name + ".ckpt")).string();
    return file() + " --quiet --set datasets.tiny_train.path=" + (root_ / "train").string() +
           " --set datasets.tiny_val.path=" + (root_ / "val").string() +
           " --set output_dir=" + (root_ / name).string() + " --set train.checkpoint=" + ckpt +
           " --set policies.1.params.checkpoint=" + ckpt +
           " --set train.episodes=" + std::to_string(episodes);
  }
  static double metric(const nlohmann::json& summary, const std::string& policy,
                       const std::string& name) {
    for (const auto& e : summary["results"])
      if (e["policy"] == policy && e["metric"] == name) return e["mean"].get<double>();
    ADD_FAILURE() << "no " << name << " for " << policy;
    return -1;
  }
  static fs::path root_, source_;
};
fs::path CurioTrainTest::root_;
fs::path CurioTrainTest::source_;

TEST_F(CurioTrainTest, TheSidecarNamesTheCommitAndADirtyTreeIsRefused) {
  ASSERT_EQ(run("curio-train", common("clean", 2)).code, 0);
  const auto side = nlohmann::json::parse(slurp(root_ / "clean.ckpt.json"));
  EXPECT_EQ(side["source"]["commit"], head());
  EXPECT_EQ(side["source"]["clean"], true);
  EXPECT_EQ(side["source"]["allow_dirty"], false);
  EXPECT_TRUE(side["policy_params"].contains("learning_rate")) << "defaults included";
  EXPECT_EQ(side["datasets"]["train"], "train");

  std::ofstream(source_ / "code.cpp") << "int main() { return 1; }\n";
  const Result dirty = run("curio-train", common("dirty", 2));
  EXPECT_EQ(dirty.code, 1) << dirty.output;
  EXPECT_NE(dirty.output.find("has uncommitted changes"), std::string::npos) << dirty.output;
  EXPECT_FALSE(fs::exists(root_ / "dirty.ckpt"));
  const Result allowed = run("curio-train", common("dirty", 2) + " --allow-dirty");
  ASSERT_EQ(allowed.code, 0) << allowed.output;
  const auto side2 = nlohmann::json::parse(slurp(root_ / "dirty.ckpt.json"));
  EXPECT_EQ(side2["source"]["clean"], false);
  EXPECT_EQ(side2["source"]["allow_dirty"], true);
  // Committed again: clean.
  ASSERT_EQ(std::system(("git -C " + curio::testing::shell_quote(source_.string()) +
                         " -c user.name=t -c user.email=t@t commit -qam fix")
                            .c_str()),
            0);
}

TEST_F(CurioTrainTest, ResumedRunEndsOnTheSameCheckpointBytes) {
  const Result whole = run("curio-train", common("whole", 6) + " --set train.validate_every=2");
  ASSERT_EQ(whole.code, 0) << whole.output;
  const Result first =
      run("curio-train", common("split", 6) + " --set train.validate_every=2 --stop-after 4");
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_FALSE(fs::exists(root_ / "split.ckpt")) << "the checkpoint waits for the last episode";
  ASSERT_TRUE(fs::exists(root_ / "split/learned_tiny_training/train_state.bin"));
  const Result rest =
      run("curio-train", common("split", 6) + " --set train.validate_every=2 --resume");
  ASSERT_EQ(rest.code, 0) << rest.output;
  const std::string a = slurp(root_ / "whole.ckpt");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(root_ / "split.ckpt"));
  EXPECT_EQ(slurp(root_ / "whole/learned_tiny_training/training_curves.csv"),
            slurp(root_ / "split/learned_tiny_training/training_curves.csv"));
  // The sidecar names the best episode and carries the curves.
  const auto side = nlohmann::json::parse(slurp(root_ / "whole.ckpt.json"));
  EXPECT_EQ(side["policy"], "learned");
  EXPECT_EQ(side["episodes"], 6);
  EXPECT_NE(side["training_curves"].get<std::string>().find("policy_entropy"), std::string::npos);
  // Resuming without a matching state, or another seed, is a different run.
  const Result other =
      run("curio-train", common("seed9", 6) + " --set train.validate_every=2 --set seed=9");
  ASSERT_EQ(other.code, 0) << other.output;
  EXPECT_NE(a, slurp(root_ / "seed9.ckpt"));
}

// A synchronous batch (train.batch_episodes) gives one checkpoint whatever the thread
// count, and a run killed while a validation was running beside the episodes resumes to it.
TEST_F(CurioTrainTest, ABatchTrainsToTheSameBytesOnOneOrTwoThreads) {
  const std::string batch = " --set train.batch_episodes=2 --set train.validate_every=2";
  const Result one = run("curio-train", common("batch1", 6) + batch + " --threads 1");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result two = run("curio-train", common("batch2", 6) + batch + " --threads 2");
  ASSERT_EQ(two.code, 0) << two.output;
  const std::string a = slurp(root_ / "batch1.ckpt");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(root_ / "batch2.ckpt"));
  const std::string curves = slurp(root_ / "batch1/learned_tiny_training/training_curves.csv");
  EXPECT_EQ(curves, slurp(root_ / "batch2/learned_tiny_training/training_curves.csv"));
  // Stopped after the first batch, its validation still running in the background.
  const Result first =
      run("curio-train", common("batchsplit", 6) + batch + " --threads 2 --stop-after 2");
  ASSERT_EQ(first.code, 0) << first.output;
  const Result rest = run("curio-train", common("batchsplit", 6) + batch + " --threads 2 --resume");
  ASSERT_EQ(rest.code, 0) << rest.output;
  EXPECT_EQ(a, slurp(root_ / "batchsplit.ckpt"));
  EXPECT_EQ(curves, slurp(root_ / "batchsplit/learned_tiny_training/training_curves.csv"));
  // A batch is not a sequence of single-episode updates.
  const Result single = run("curio-train", common("single", 6) + " --set train.validate_every=2");
  ASSERT_EQ(single.code, 0) << single.output;
  EXPECT_NE(a, slurp(root_ / "single.ckpt"));
  const auto side = nlohmann::json::parse(slurp(root_ / "batch2.ckpt.json"));
  EXPECT_EQ(side["batch_episodes"], 2);
  EXPECT_EQ(side["processes"], 1);
}

// A training sweep trains once per value, each with its own checkpoint, and tables the
// validation recall that picked each checkpoint.
TEST_F(CurioTrainTest, ATrainingSweepTrainsEveryValue) {
  const std::string file =
      std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/train_sweep_tiny.yaml";
  const std::string args =
      file + " --quiet --set datasets.tiny_train.path=" + (root_ / "train").string() +
      " --set datasets.tiny_val.path=" + (root_ / "val").string() +
      " --set output_dir=" + (root_ / "sweep").string() + " --set train.episodes=2";
  const Result r = run("curio-train", args);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path out = root_ / "sweep" / "train_sweep_tiny";
  const std::string a = slurp(out / "gamma_0.5.ckpt"), b = slurp(out / "gamma_0.9.ckpt");
  ASSERT_FALSE(a.empty());
  EXPECT_NE(a, b) << "gamma changes the updates";
  EXPECT_TRUE(fs::exists(out / "gamma_0.5_training" / "training_curves.csv"));
  const auto table = nlohmann::json::parse(slurp(out / "sweep.json"));
  ASSERT_EQ(table["best_validation"].size(), 2u);
  const size_t best =
      table["best_validation"][0].get<double>() >= table["best_validation"][1].get<double>() ? 0
                                                                                             : 1;
  EXPECT_EQ(table["best"], table["values"][best]);
  const auto side = nlohmann::json::parse(slurp(out / "gamma_0.9.ckpt.json"));
  EXPECT_EQ(side["policy_params"]["gamma"], 0.9);
  EXPECT_NE(slurp(out / "sweep.md").find("| 0.9 |"), std::string::npos);
}

TEST_F(CurioTrainTest, TrainingImprovesRecallOverTheUntrainedStart) {
  const Result train = run("curio-train", common("long", 40));
  ASSERT_EQ(train.code, 0) << train.output;
  ASSERT_TRUE(fs::exists(root_ / "long.ckpt"));
  // policies: [0] the untrained network (same seed), [1] the checkpoint just written.
  const Result eval = run("curio-run", common("long", 40));
  ASSERT_EQ(eval.code, 0) << eval.output;
  const auto summary = nlohmann::json::parse(slurp(root_ / "long/learned_tiny/summary.json"));
  const double before = metric(summary, "Untrained", "R@20");
  const double after = metric(summary, "Trained", "R@20");
  EXPECT_GT(after, before + 0.15) << "untrained " << before << ", trained " << after;
  EXPECT_GT(metric(summary, "Trained", "AUC"), metric(summary, "Untrained", "AUC"));
}

}  // namespace
