// SPDX-License-Identifier: MIT
// A result records what it was computed from (run.json "inputs": every dataset's scenes and
// images, every checkpoint and sidecar a plug-in reads), and --resume and --merge refuse a
// change, naming it. No output may land on an input.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::read_text;
using curio::testing::snapshot;
using curio::testing::write;

class HostileInputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = curio::testing::suite_root("hostile_inputs");
    ::setenv("CURIO_SOURCE_TREE", "", 1);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path source(const std::string& rel) { return fs::path(CURIO_TEST_SOURCE_DIR) / rel; }
  /// tiny.yaml on its own copy of the data, with Ours (a checkpoint) beside Random.
  static std::string args(const std::string& name, const std::string& extra = "") {
    return q(root_ / "exp.yaml") +
           " --quiet --set datasets.tiny.path=" + q(root_ / ("data_" + name)) +
           " --set output_dir=" + q(root_ / name) + extra;
  }
  static void write_experiment() {
    std::string yaml = read_text(source("tests/data/experiments/tiny.yaml"));
    yaml.replace(yaml.find("  - {label: Entropy+Context"), std::string::npos,
                 "  - {label: Ours, type: learned, params: {checkpoint: ours.ckpt}}\n");
    write(root_ / "exp.yaml", yaml);
    fs::copy_file(source("experiments/checkpoints/learned.ckpt"), root_ / "ours.ckpt",
                  fs::copy_options::overwrite_existing);
    fs::copy_file(source("experiments/checkpoints/learned.ckpt.json"), root_ / "ours.ckpt.json",
                  fs::copy_options::overwrite_existing);
  }
  static curio::testing::Outcome run(const std::string& a) {
    return curio::testing::run_tool("curio-run", a, root_);
  }
  static fs::path root_;
};
fs::path HostileInputs::root_;

void expect_refused(const curio::testing::Outcome& r, const std::string& needle) {
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
}

TEST_F(HostileInputs, ResumeRefusesADatasetOrCheckpointThatChanged) {
  write_experiment();
  ASSERT_EQ(run(args("a")).code, 0);
  const auto record = nlohmann::json::parse(read_text(root_ / "a" / "tiny" / "run.json"));
  ASSERT_TRUE(record["inputs"]["datasets"].contains("tiny")) << record.dump(2);
  EXPECT_EQ(record["inputs"]["files"]["policies[1].params.checkpoint"]["sha256"]
                .get<std::string>()
                .size(),
            64u);
  EXPECT_TRUE(record["inputs"]["files"].contains("policies[1].params.checkpoint sidecar"))
      << "the shipped checkpoint has a sidecar: " << record.dump(2);
  const fs::path unit = root_ / "a" / "tiny" / "random" / "tiny";

  // Another valid checkpoint in the same file, one fold deleted, --resume: refused.
  fs::copy_file(source("experiments/checkpoints/paper_regime/learned.ckpt"), root_ / "ours.ckpt",
                fs::copy_options::overwrite_existing);
  fs::remove(unit / "fold_01.csv");
  expect_refused(run(args("a") + " --resume"), "policies[1].params.checkpoint changed (sha256 ");
  fs::copy_file(source("experiments/checkpoints/learned.ckpt"), root_ / "ours.ckpt",
                fs::copy_options::overwrite_existing);

  // The dataset's scenes.json edited (still valid JSON, the same scenes).
  const fs::path scenes = root_ / "data_a" / "scenes.json";
  const std::string original = read_text(scenes);
  write(scenes, original + "\n");
  expect_refused(run(args("a") + " --resume"), "dataset 'tiny': scenes.json changed");
  write(scenes, original);

  // One image's bytes changed.
  const fs::path image = *fs::directory_iterator(root_ / "data_a" / "images");
  const std::string pixels = read_text(image);
  write(image, pixels + std::string(16, '\0'));
  expect_refused(run(args("a") + " --resume"), "dataset 'tiny': its images changed");
  write(image, pixels);

  // Everything as it was: the resume completes the missing fold.
  const auto ok = run(args("a") + " --resume");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(unit / "fold_01.csv"));
}

TEST_F(HostileInputs, MergeRefusesShardsThatReadOtherData) {
  write_experiment();
  ASSERT_EQ(run(args("s", " --shard 0/2")).code, 0);
  const fs::path scenes = root_ / "data_s" / "scenes.json";
  write(scenes, read_text(scenes) + " ");
  ASSERT_EQ(run(args("s", " --shard 1/2 --set output_dir=" + q(root_ / "s1"))).code, 0);
  const auto merged = curio::testing::run_tool(
      "curio-report",
      q(root_ / "merged") + " --merge " + q(root_ / "s" / "tiny") + " " + q(root_ / "s1" / "tiny"),
      root_);
  expect_refused(merged, "read other inputs than");
  EXPECT_NE(merged.out.find("dataset 'tiny': scenes.json changed"), std::string::npos)
      << merged.out;
  EXPECT_FALSE(fs::exists(root_ / "merged" / "summary.json"));
}

TEST_F(HostileInputs, NoOutputMayLandOnAnInput) {
  write_experiment();
  // train.checkpoint naming the experiment file itself.
  const fs::path exp = source("tests/data/experiments/learned_tiny.yaml");
  const fs::path copy = root_ / "train" / "learned_tiny.yaml";
  write(copy, read_text(exp));
  const std::string before = read_text(copy);
  const auto train = curio::testing::run_tool(
      "curio-train",
      q(copy) + " --quiet --set datasets.tiny_train.path=" + q(root_ / "tt") +
          " --set datasets.tiny_val.path=" + q(root_ / "tv") + " --set output_dir=" +
          q(root_ / "train_out") + " --set train.checkpoint=" + q(copy) + " --set train.episodes=2",
      root_);
  expect_refused(train, "the output policy_training.checkpoint (" + copy.string() +
                            ") is the experiment file (" + copy.string() +
                            "), an input of the run");
  EXPECT_EQ(read_text(copy), before);
  EXPECT_FALSE(fs::exists(root_ / "train_out"));

  // The results directory holding the dataset: --force would clear it.
  const fs::path out = root_ / "holds";
  const auto r =
      run(q(root_ / "exp.yaml") + " --quiet --set datasets.tiny.path=" + q(out / "tiny" / "data") +
          " --set output_dir=" + q(out));
  expect_refused(
      r, "the output results directory (" + (out / "tiny").string() + ") holds dataset 'tiny' (");
  EXPECT_FALSE(fs::exists(out / "tiny" / "run.json"));
  // The same file through a symbolic link is the same file.
  fs::create_symlink(copy, root_ / "link.yaml");
  const auto linked = curio::testing::run_tool(
      "curio-train",
      q(copy) + " --quiet --set datasets.tiny_train.path=" + q(root_ / "tt") +
          " --set datasets.tiny_val.path=" + q(root_ / "tv") + " --set output_dir=" +
          q(root_ / "train_out") + " --set train.checkpoint=" + q(root_ / "link.yaml"),
      root_);
  expect_refused(linked, ") is the experiment file (");
  EXPECT_EQ(read_text(copy), before);
}

}  // namespace
