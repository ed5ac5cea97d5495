// SPDX-License-Identifier: MIT
// Hostile training runs: a corrupt or missing state, a corrected output path, a checkpoint
// folder that cannot be written, and kill -9 in the middle of curio-train and curio-run.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::read_text;

class HostileTrain : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_hostile_train_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
    ::setenv("CURIO_SOURCE_TREE", "", 1);  // provenance is curio_train_test's concern
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string args(const std::string& name, int episodes, const fs::path& ckpt) {
    return q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/learned_tiny.yaml") +
           " --quiet --set datasets.tiny_train.path=" + q(root_ / "train") +
           " --set datasets.tiny_val.path=" + q(root_ / "val") +
           " --set output_dir=" + q(root_ / name) + " --set train.checkpoint=" + q(ckpt) +
           " --set policies.1.params.checkpoint=" + q(ckpt) +
           " --set train.episodes=" + std::to_string(episodes) + " --set train.validate_every=2";
  }
  static curio::testing::Outcome train(const std::string& a) {
    return curio::testing::run_tool("curio-train", a, root_);
  }
  static fs::path state(const std::string& name) {
    return root_ / name / "learned_tiny_training" / "train_state.bin";
  }
  static fs::path root_;
};
fs::path HostileTrain::root_;

TEST_F(HostileTrain, AFlippedBitInTheStateIsRefused) {
  ASSERT_EQ(train(args("flip", 4, root_ / "flip.ckpt") + " --stop-after 2").code, 0);
  std::string bytes = read_text(state("flip"));
  ASSERT_GT(bytes.size(), 200u);
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(state("flip"), std::ios::binary) << bytes;
  const auto r = train(args("flip", 4, root_ / "flip.ckpt") + " --resume");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("checksum mismatch"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(root_ / "flip.ckpt"));
}

TEST_F(HostileTrain, ATestSplitIsRefusedAsTheValidationSet) {
  const fs::path ckpt = root_ / "testval" / "c.ckpt";
  const auto r = train(args("testval", 2, ckpt) + " --set datasets.tiny_val.generate.subset=test");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("validation_dataset: 'tiny_val' is the test subset of standard"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(root_ / "testval"));
}

TEST_F(HostileTrain, ResumeWithoutAStateIsAnError) {
  const auto r = train(args("nostate", 4, root_ / "nostate.ckpt") + " --resume");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--resume: no training state"), std::string::npos) << r.out;
}

TEST_F(HostileTrain, AnUnwritableCheckpointFolderFailsBeforeTheFirstEpisode) {
  std::ofstream(root_ / "plainfile") << "x";
  const auto r = train(args("unwritable", 4, root_ / "plainfile" / "a.ckpt"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("is not writable"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(state("unwritable")));
}

TEST_F(HostileTrain, MessagesNameTheCheckpointKeyAsTheFileSpellsIt) {
  fs::create_directories(root_ / "a_folder");
  const auto r = train(args("key_new", 4, root_ / "a_folder"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("policy_training.checkpoint '" + (root_ / "a_folder").string() +
                       "' is a directory, not a file path"),
            std::string::npos)
      << r.out;
  // The same file with the section's old name: the message says train.checkpoint.
  std::string text =
      read_text(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/learned_tiny.yaml");
  text.replace(text.find("\npolicy_training:"), 17, "\ntrain:");
  fs::create_directories(root_ / "old");
  std::ofstream(root_ / "old" / "learned_tiny.yaml") << text;
  std::string a = args("key_old", 4, root_ / "a_folder");
  a.replace(0, a.find(" --quiet"), q(root_ / "old" / "learned_tiny.yaml"));
  const auto old = train(a);
  EXPECT_EQ(old.code, 1) << old.out;
  EXPECT_NE(old.out.find("'train:' is the old name of 'policy_training:'"), std::string::npos)
      << old.out;
  EXPECT_NE(old.out.find("train.checkpoint '" + (root_ / "a_folder").string() + "' is a directory"),
            std::string::npos)
      << old.out;
  EXPECT_EQ(old.out.find("policy_training.checkpoint"), std::string::npos) << old.out;
}

TEST_F(HostileTrain, ACorrectedCheckpointPathStillResumes) {
  ASSERT_EQ(train(args("moved", 4, root_ / "first.ckpt") + " --stop-after 2").code, 0);
  // Only train.checkpoint changes (a later --set wins): where a file goes, not what is computed.
  const auto r = train(args("moved", 4, root_ / "first.ckpt") +
                       " --set train.checkpoint=" + q(root_ / "second.ckpt") + " --resume");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(root_ / "second.ckpt"));
  // And the bytes equal an uninterrupted run's.
  ASSERT_EQ(train(args("straight", 4, root_ / "straight.ckpt")).code, 0);
  EXPECT_EQ(read_text(root_ / "second.ckpt"), read_text(root_ / "straight.ckpt"));
}

// Starts `command` (bin/<tool> args), waits until `ready` exists, then kills it with SIGKILL.
void kill_when(const std::string& tool, const std::string& a, const fs::path& ready) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(CURIO_TEST_BIN_DIR) + "/" + tool + " " + a + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(ready)) break;
    if (::waitpid(pid, &status, WNOHANG) == pid) return;  // finished before the kill
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
}

TEST_F(HostileTrain, KillNineThenResumeEndsOnTheSameCheckpoint) {
  kill_when("curio-train", args("killed", 6, root_ / "killed.ckpt"), state("killed"));
  ASSERT_TRUE(fs::exists(state("killed")));
  const auto r = train(args("killed", 6, root_ / "killed.ckpt") + " --resume");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(train(args("unkilled", 6, root_ / "unkilled.ckpt")).code, 0);
  EXPECT_EQ(read_text(root_ / "killed.ckpt"), read_text(root_ / "unkilled.ckpt"));
}

TEST_F(HostileTrain, KillNineThenResumeOfCurioRunWritesTheSameBytes) {
  const std::string base =
      q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
      " --quiet --threads 1 --set datasets.tiny.path=" + q(root_ / "tinydata") +
      " --set protocol.rounds=30 --set 'protocol.recall_at=[1, 5]'";
  ASSERT_EQ(curio::testing::run_tool("curio-run",
                                     base + " --set output_dir=" + q(root_ / "r_whole"), root_)
                .code,
            0);
  const fs::path first_fold = root_ / "r_cut" / "tiny" / "random" / "tiny" / "fold_00.csv";
  kill_when("curio-run", base + " --set output_dir=" + q(root_ / "r_cut"), first_fold);
  const auto r = curio::testing::run_tool(
      "curio-run", base + " --resume --set output_dir=" + q(root_ / "r_cut"), root_);
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f :
       {"summary.json", "table.md", "random/tiny/fold_01.csv", "entropy_context/tiny/fold_01.csv"})
    EXPECT_EQ(read_text(root_ / "r_cut" / "tiny" / f), read_text(root_ / "r_whole" / "tiny" / f))
        << f;
}

}  // namespace
