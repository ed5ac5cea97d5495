// SPDX-License-Identifier: MIT
// End to end: `mpirun -np 2 curio-run` spreads the units over two processes and writes the
// bytes of a one-process run (and resumes like one).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;
using curio::testing::shell_quote;

const std::string mpiexec = CURIO_TEST_MPIEXEC;
const std::string bin = CURIO_TEST_BIN_DIR;

// A fresh directory for one test, with its own dataset cache, and mpirun allowed as root
// (CI runs as root). False when the tools were built without MPI: the test skips.
bool prepare_mpi_test(const fs::path& root) {
  fs::create_directories(root);
  const auto version = curio::testing::run_command(bin + "/curio-run --version", root / "io");
  if (mpiexec.empty() || version.out.find("MPI") == std::string::npos) return false;
  ::setenv("CURIO_CACHE_DIR", (root / "cache").c_str(), 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  return true;
}
constexpr const char* kNoMpi =
    "built without MPI (install libopenmpi-dev openmpi-bin: scripts/setup.sh does)";

TEST(CurioRunMpi, TwoRanksWriteTheBytesOfOneProcess) {
  const fs::path root =
      fs::temp_directory_path() / ("curio_mpi_test_" + std::to_string(::getpid()));
  if (!prepare_mpi_test(root)) GTEST_SKIP() << kNoMpi;
  const std::string args =
      shell_quote(std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml") +
      " --quiet --set datasets.tiny.path=" + shell_quote((root / "data").string());
  const auto one = curio::testing::run_command(
      bin + "/curio-run " + args + " --set output_dir=" + shell_quote((root / "one").string()),
      root / "io");
  ASSERT_EQ(one.exit_code, 0) << one.all();
  const auto two = curio::testing::run_command(
      shell_quote(mpiexec) + " --oversubscribe -np 2 " + bin + "/curio-run " + args +
          " --set output_dir=" + shell_quote((root / "two").string()),
      root / "io");
  ASSERT_EQ(two.exit_code, 0) << two.all();
  for (const char* f : {"summary.json", "table.md", "table.tex", "random/tiny/fold_00.csv",
                        "random/tiny/fold_01.csv", "entropy_context/tiny/fold_00.csv",
                        "entropy_context/tiny/fold_01_recognition.csv"})
    EXPECT_EQ(read_text(root / "two/tiny" / f), read_text(root / "one/tiny" / f)) << f;
  EXPECT_NE(read_text(root / "two/tiny/manifest.json").find("\"processes\": 2"), std::string::npos);
  // A rank's refusal stops every rank: the directory now holds results.
  const auto again = curio::testing::run_command(
      shell_quote(mpiexec) + " --oversubscribe -np 2 " + bin + "/curio-run " + args +
          " --set output_dir=" + shell_quote((root / "two").string()),
      root / "io");
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.all().find("pass --resume to complete it"), std::string::npos) << again.all();
  fs::remove_all(root);
}

// `mpirun -np 2 curio-train` runs each batch's episodes on both ranks and writes the
// checkpoint of one process with the same batch.
TEST(CurioTrainMpi, TwoRanksTrainTheCheckpointOfOneProcess) {
  const fs::path root =
      fs::temp_directory_path() / ("curio_mpi_train_test_" + std::to_string(::getpid()));
  if (!prepare_mpi_test(root)) GTEST_SKIP() << kNoMpi;
  ::setenv("CURIO_SOURCE_TREE", "", 1);
  auto args = [&](const std::string& name) {
    return shell_quote(std::string(CURIO_TEST_SOURCE_DIR) +
                       "/tests/data/experiments/learned_tiny.yaml") +
           " --quiet --threads 1 --set datasets.tiny_train.path=" +
           shell_quote((root / "train").string()) +
           " --set datasets.tiny_val.path=" + shell_quote((root / "val").string()) +
           " --set train.episodes=4 --set train.batch_episodes=2 --set train.validate_every=2" +
           " --set output_dir=" + shell_quote((root / name).string()) +
           " --set train.checkpoint=" + shell_quote((root / (name + ".ckpt")).string());
  };
  const auto one = curio::testing::run_command(bin + "/curio-train " + args("one"), root / "io");
  ASSERT_EQ(one.exit_code, 0) << one.all();
  const auto two = curio::testing::run_command(
      shell_quote(mpiexec) + " --oversubscribe -np 2 " + bin + "/curio-train " + args("two"),
      root / "io");
  ASSERT_EQ(two.exit_code, 0) << two.all();
  const std::string a = read_text(root / "one.ckpt");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(read_text(root / "two.ckpt"), a);
  EXPECT_EQ(read_text(root / "two/learned_tiny_training/training_curves.csv"),
            read_text(root / "one/learned_tiny_training/training_curves.csv"));
  EXPECT_NE(read_text(root / "two.ckpt.json").find("\"processes\": 2"), std::string::npos);
  // A refusal on rank 0 (an earlier training, no --resume) stops both ranks.
  const auto again = curio::testing::run_command(
      shell_quote(mpiexec) + " --oversubscribe -np 2 " + bin + "/curio-train " + args("two"),
      root / "io");
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.all().find("pass --resume to"), std::string::npos) << again.all();
  fs::remove_all(root);
}

}  // namespace
