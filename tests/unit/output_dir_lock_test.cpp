// SPDX-License-Identifier: MIT
// One writer per directory (curio/engine/files/output_dir.hpp): starters racing for a
// directory, with and without a stale lock file, never hold it together.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <curio/engine/files/output_dir.hpp>
#include <curio/errors.hpp>

namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("curio_lock_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A child that tries to take the lock; while it holds it, it proves it is alone by creating
// "holder" with O_EXCL (a second holder at the same time cannot), then removes it.
// Exit 0: held alone; 1: refused; 2: held together with another.
[[noreturn]] void starter(const fs::path& dir, int hold_us) {
  int code = 1;
  try {
    curio::DirectoryLock lock(dir.string(), "race-test");
    const fs::path holder = dir / "holder";
    const int fd = ::open(holder.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd < 0) ::_exit(2);
    ::usleep(static_cast<useconds_t>(hold_us));
    ::close(fd);
    ::unlink(holder.c_str());
    code = 0;
  } catch (const curio::Error&) {
    code = 1;
  }
  ::_exit(code);
}

struct Race {
  int won = 0, refused = 0, together = 0;
};

Race race(const fs::path& dir, int starters, int hold_us) {
  std::vector<pid_t> pids;
  for (int i = 0; i < starters; ++i) {
    const pid_t pid = ::fork();
    if (pid == 0) starter(dir, hold_us);
    pids.push_back(pid);
  }
  Race r;
  for (const pid_t pid : pids) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 3;
    (code == 0 ? r.won : code == 1 ? r.refused : r.together)++;
  }
  return r;
}

TEST(DirectoryLock, RacingStartersNeverShareTheDirectory) {
  const fs::path dir = scratch("race");
  int won = 0;
  for (int round = 0; round < 150; ++round) {
    // Every other round begins with a stale lock file: the text of a writer that is gone
    // (no flock held), the case where a read-remove-link take-over let two starters in.
    if (round % 2 == 0)
      std::ofstream(dir / curio::kLockFile) << "pid 999999\nhost h\ntool curio-run\nsince X\n";
    const Race r = race(dir, 3, 2000);
    ASSERT_EQ(r.together, 0) << "round " << round << ": two starters held the directory at once";
    ASSERT_GE(r.won, 1) << "round " << round << ": nobody got the directory";
    won += r.won;
    ASSERT_FALSE(fs::exists(dir / curio::kLockFile)) << "the last holder removes the lock file";
  }
  EXPECT_GE(won, 150);
  fs::remove_all(dir);
}

TEST(DirectoryLock, AHeldLockNamesItsHolderAndAGoneOneIsTakenOver) {
  const fs::path dir = scratch("holder");
  {
    curio::DirectoryLock first(dir.string(), "curio-run");
    EXPECT_NE(
        curio::directory_writer(dir.string()).find("curio-run (pid " + std::to_string(::getpid())),
        std::string::npos);
    try {
      curio::DirectoryLock second(dir.string(), "curio-train");
      ADD_FAILURE() << "a second writer took a held lock";
    } catch (const curio::Error& e) {
      EXPECT_NE(std::string(e.what()).find("is being written by curio-run"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(curio::directory_writer(dir.string()), "");
  // A huge stale lock file is read only as far as a holder's name can go.
  std::ofstream(dir / curio::kLockFile) << "pid 1\n" << std::string(1 << 22, 'x');
  EXPECT_EQ(curio::directory_writer(dir.string()), "") << "nobody holds it";
  { curio::DirectoryLock taken(dir.string(), "curio-run"); }
  EXPECT_FALSE(fs::exists(dir / curio::kLockFile));
  fs::remove_all(dir);
}

}  // namespace
