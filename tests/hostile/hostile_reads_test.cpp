// SPDX-License-Identifier: MIT
// Every read is bounded: a FIFO, a device or a directory where a checkpoint, a plug-in, an
// image or a scenes file belongs is refused at once with what it is; an image with more
// objects than curio takes is refused where it is read; and a stray shared object in a
// plug-in folder is never loaded by a run that does not name it.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::read_text;
using curio::testing::write;

class HostileReads : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = curio::testing::suite_root("hostile_reads");
    ::mkfifo((root_ / "fifo").c_str(), 0600);
    // A run that renders the dataset once.
    ASSERT_EQ(run("--set output_dir=" + q(root_ / "first")).code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static curio::testing::Outcome run(const std::string& args) {
    return curio::testing::run_tool(
        "curio-run",
        q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
            " --quiet --set datasets.tiny.path=" + q(root_ / "data") + " " + args,
        root_);
  }
  static fs::path root_;
};
fs::path HostileReads::root_;

// Each of these waited for ever (a FIFO) or read without end (/dev/zero) before.
TEST_F(HostileReads, NonRegularFilesAreRefusedAtOnce) {
  const std::pair<std::string, std::string> cases[] = {
      {"--set policies.1.type=learned --set policies.1.params.checkpoint=" + q(root_ / "fifo"),
       "is a named pipe (FIFO), not a checkpoint"},
      {"--set policies.1.type=learned --set policies.1.params.checkpoint=/dev/zero",
       "'/dev/zero' is a device, not a checkpoint"},
      {"--set policies.1.type=learned --set policies.1.params.checkpoint=" + q(root_),
       "is a directory, not a checkpoint"},
      {"--set policies.1.type= --set policies.1.path=" + q(root_ / "fifo"),
       "not a regular file (a plug-in is a shared object"},
  };
  for (const auto& [args, needle] : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run("--set output_dir=" + q(root_ / "nr") + " " + args);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.code, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << args << ": " << r.out;
    EXPECT_LT(s, 30.0) << args;
  }
  // An image that is a FIFO, inside a dataset that import-clevr copies.
  const fs::path clevr = root_ / "clevr";
  fs::create_directories(clevr / "images");
  ::mkfifo((clevr / "images" / "CLEVR_x_000000.png").c_str(), 0600);
  nlohmann::json scenes =
      nlohmann::json::parse(read_text(CURIO_TEST_DATA_DIR "/clevr-real/scenes.json"));
  scenes["scenes"] = nlohmann::json::array({scenes["scenes"][0]});
  scenes["scenes"][0]["image_filename"] = "CLEVR_x_000000.png";
  write(clevr / "scenes.json", scenes.dump());
  const auto imp =
      curio::testing::run_tool("curio-data",
                               "import-clevr --scenes " + q(clevr / "scenes.json") + " --images " +
                                   q(clevr / "images") + " --out " + q(root_ / "imported"),
                               root_);
  EXPECT_NE(imp.code, 0) << imp.out;
  EXPECT_NE(imp.out.find("is a named pipe (FIFO), not an image file"), std::string::npos)
      << imp.out;
}

TEST_F(HostileReads, TooManyObjectsAreRefusedWhereTheSceneIsRead) {
  nlohmann::json scenes = nlohmann::json::parse(read_text(root_ / "data" / "scenes.json"));
  auto& objects = scenes["scenes"][0]["objects"];
  const nlohmann::json one = objects[0];
  while (objects.size() < 101) objects.push_back(one);
  const fs::path data = root_ / "crowded";
  fs::copy(root_ / "data", data, fs::copy_options::recursive);
  write(data / "scenes.json", scenes.dump());
  const auto r = curio::testing::run_tool(
      "curio-run",
      q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
          " --quiet --set datasets.tiny.path=" + q(data) +
          " --set output_dir=" + q(root_ / "crowded_out"),
      root_);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("scenes[0].objects: holds 101 objects; curio takes at most 100 per image"),
            std::string::npos)
      << r.out;
}

// A stray libcurio_*.so whose constructor calls exit(): a run that does not name it never
// loads it, and a listing, which opens every file, says which file ended the process.
TEST_F(HostileReads, AStrayPluginIsNotLoadedAndIsNamedWhenItEndsAListing) {
  const fs::path stray = root_ / "stray";
  fs::create_directories(stray);
  fs::copy_file(FIXTURE_STRAY_EXITS, stray / "libcurio_policy_stray.so");
  ::setenv("CURIO_PLUGIN_PATH", stray.c_str(), 1);
  const auto r = run("--set output_dir=" + q(root_ / "with_stray"));
  const auto list = curio::testing::run_tool("curio-run", "--list-plugins", root_);
  ::unsetenv("CURIO_PLUGIN_PATH");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(list.code, 0) << list.out;
  EXPECT_NE(list.out.find("ended while loading the plug-in '" +
                          (stray / "libcurio_policy_stray.so").string()),
            std::string::npos)
      << list.out;
}

// A cache that cannot be created names the folder and the cause, not the ENOENT of the
// open that followed (root writes read-only folders, so a file stands in the way here).
TEST_F(HostileReads, ACacheThatCannotBeCreatedSaysWhy) {
  write(root_ / "a_file", "x");
  const std::string cache = (root_ / "a_file" / "cache").string();
  ::setenv("CURIO_CACHE_DIR", cache.c_str(), 1);
  const auto bad = curio::testing::run_tool(
      "curio-run",
      q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
          " --quiet --set output_dir=" + q(root_ / "nocache2"),
      root_);
  ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("cannot create its folder '" + cache + "/datasets': Not a directory"),
            std::string::npos)
      << bad.out;
}

// Without HOME (and without CURIO_CACHE_DIR or XDG_CACHE_HOME) the cache is the account's
// own home from the password database, never a shared folder of /tmp; a cached dataset that
// others may write is refused, naming CURIO_CACHE_DIR.
TEST_F(HostileReads, TheCacheIsNeverASharedFolder) {
  const std::string tiny = q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml");
  const auto first = curio::testing::run_tool(
      "curio-run", tiny + " --quiet --set output_dir=" + q(root_ / "shared1"), root_);
  ASSERT_EQ(first.code, 0) << first.out;
  // The dataset this suite rendered into its own cache, made writable by anyone.
  fs::path rendered;
  for (const auto& e : fs::directory_iterator(root_ / "cache" / "datasets"))
    if (fs::exists(e.path() / "scenes.json")) rendered = e.path();
  ASSERT_FALSE(rendered.empty());
  fs::permissions(rendered / "scenes.json", fs::perms::others_write, fs::perm_options::add);
  const auto poisoned = curio::testing::run_tool(
      "curio-run", tiny + " --quiet --set output_dir=" + q(root_ / "shared2"), root_);
  fs::permissions(rendered / "scenes.json", fs::perms::others_write, fs::perm_options::remove);
  EXPECT_EQ(poisoned.code, 1) << poisoned.out;
  EXPECT_NE(poisoned.out.find("may be written by others; curio does not trust it"),
            std::string::npos)
      << poisoned.out;
  EXPECT_NE(poisoned.out.find("CURIO_CACHE_DIR"), std::string::npos) << poisoned.out;
  // No HOME at all: not /tmp/curio-cache.
  const auto homeless =
      curio::testing::run_command("env -u HOME -u CURIO_CACHE_DIR -u XDG_CACHE_HOME " +
                                      std::string(CURIO_TEST_BIN_DIR) + "/curio-run --list",
                                  root_ / ".homeless");
  EXPECT_EQ(homeless.all().find("/tmp/curio-cache"), std::string::npos) << homeless.all();
}

// A reader that closes the pipe early does not kill a run that prints: it ends with 0 and
// its results are whole.
TEST_F(HostileReads, AClosedStdoutDoesNotKillARun) {
  const std::string tiny = q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml");
  const fs::path status = root_ / "piped.status";
  const auto r =
      curio::testing::run_command("( " + std::string(CURIO_TEST_BIN_DIR) + "/curio-run " + tiny +
                                      " --set output_dir=" + q(root_ / "piped") +
                                      " 2>&1; echo $? > " + q(status) + " ) | head -c 1 >/dev/null",
                                  root_ / ".piped");
  EXPECT_EQ(read_text(status), "0\n") << "curio-run's exit status, " << r.all();
  EXPECT_TRUE(fs::exists(root_ / "piped" / "tiny" / "summary.json")) << r.all();
}

}  // namespace
