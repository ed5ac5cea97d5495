// SPDX-License-Identifier: MIT
// Output directory rules (curio/engine/files/output_dir.hpp).
#include <curio/engine/files/output_dir.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <locale>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/host/unit_guard.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

std::string this_host() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string owner_kind(const fs::path& dir) {
  std::ifstream in(dir / kOwnerMarker);
  if (!in) return "";
  std::string line;
  std::getline(in, line);
  return trimmed(line);
}

struct LockHolder {
  long pid = -1;
  long supervisor = -1;  ///< the holder's supervisor (supervise_units), -1 without one
  std::string host, tool, since;
};

// A lock file names its holder in a few short lines; anything longer is not curio's, and is
// read only this far.
constexpr size_t kMaxLockBytes = 4096;

LockHolder parse_holder(const std::string& text) {
  LockHolder h;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  std::string key;
  while (in >> key) {
    if (key == "pid")
      in >> h.pid;
    else if (key == "host")
      in >> h.host;
    else if (key == "supervisor")
      in >> h.supervisor;
    else if (key == "tool")
      in >> h.tool;
    else if (key == "since")
      in >> h.since;
  }
  return h;
}

// The holder named in the open lock file `fd`, read from its start, at most kMaxLockBytes.
LockHolder read_holder(int fd) {
  std::string text(kMaxLockBytes, '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<size_t>(n) : 0);
  return parse_holder(text);
}

// A holder whose supervisor is gone is being killed with it (PR_SET_PDEATHSIG): the kernel
// frees its lock within moments, and a starter right after `kill -9` of the run's pid (a
// resume) waits for that instead of being refused. Returns whether the lock was taken.
bool wait_for_an_ending_holder(int fd) {
  const LockHolder h = read_holder(fd);
  if (h.supervisor <= 0 || h.host != this_host() ||
      !(::kill(static_cast<pid_t>(h.supervisor), 0) != 0 && errno == ESRCH))
    return false;
  for (int i = 0; i < 400; ++i) {  // 2 s
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  errno = EWOULDBLOCK;
  return false;
}

std::string holder_text(const LockHolder& h) {
  return (h.tool.empty() ? std::string("another curio tool") : h.tool) + " (pid " +
         (h.pid > 0 ? std::to_string(h.pid) : std::string("?")) + " on " +
         (h.host.empty() ? "?" : h.host) + " since " + (h.since.empty() ? "?" : h.since) + ")";
}

}  // namespace

OutputState inspect_output_directory(const std::string& dir, const std::string& kind) {
  std::error_code ec;
  const fs::path p(dir);
  if (!fs::exists(p, ec)) return OutputState::absent;
  if (!fs::is_directory(p, ec)) return OutputState::foreign;
  bool any = false;
  for (const auto& entry : fs::directory_iterator(p, ec)) {
    if (entry.path().filename() == kLockFile) continue;
    any = true;
    break;
  }
  if (ec) return OutputState::foreign;
  if (!any) return OutputState::empty;
  return owner_kind(p) == kind ? OutputState::owned : OutputState::foreign;
}

void check_output_directory(const std::string& dir, const std::string& kind, bool force,
                            const std::string& option) {
  switch (inspect_output_directory(dir, kind)) {
    case OutputState::absent:
    case OutputState::empty: return;
    case OutputState::owned:
      if (force) return;
      throw Error(option + " '" + dir + "' already holds " + kind +
                  " written by curio; pass --force to replace it, or choose a new directory");
    case OutputState::foreign: break;
  }
  if (!fs::is_directory(dir)) throw Error(option + " '" + dir + "' exists and is not a directory");
  throw Error(option + " '" + dir + "' is not empty and was not written by curio as " + kind +
              " (no " + kOwnerMarker +
              "); curio never replaces such a directory, even with "
              "--force: choose a new or empty directory");
}

void mark_output_directory(const std::string& dir, const std::string& kind) {
  write_file_atomic((fs::path(dir) / kOwnerMarker).string(), kind + "\n");
}

void clear_owned_directory(const std::string& dir, const std::string& kind) {
  const OutputState state = inspect_output_directory(dir, kind);
  if (state == OutputState::absent || state == OutputState::empty) return;
  if (state != OutputState::owned)
    throw Error("refusing to clear '" + dir + "': curio did not write it as " + kind);
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename() == kLockFile || entry.path().filename() == kOwnerMarker) continue;
    std::error_code ec;
    fs::remove_all(entry.path(), ec);
    if (ec) throw Error("cannot remove '" + entry.path().string() + "': " + ec.message());
  }
}

DirectoryLock::DirectoryLock(std::string dir, const std::string& tool)
    : dir_(std::move(dir)), path_((fs::path(dir_) / kLockFile).string()) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec && !fs::is_directory(dir_))
    throw Error("cannot create output directory '" + dir_ + "': " + ec.message());
  // The claim is an flock on the lock file, which the kernel gives to one process at a time
  // and drops when that process ends however it ends: a lock file left by a killed run is
  // simply taken, and two runs starting together cannot both win it. The file's text only
  // says who holds it. The holder unlinks the file before it lets go, so a starter that
  // opened the old file may lock an unlinked one: it checks that the path still names the
  // file it locked, and starts again otherwise.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0)
      throw Error("cannot lock output directory '" + dir_ + "': " + std::strerror(errno) +
                  " (creating " + path_ + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0 && !wait_for_an_ending_holder(fd)) {
      const int err = errno;
      const LockHolder h = read_holder(fd);
      ::close(fd);
      if (err != EWOULDBLOCK)
        throw Error("cannot lock output directory '" + dir_ + "': " + std::strerror(err));
      throw Error("output directory '" + dir_ + "' is being written by " + holder_text(h) +
                  "; wait for it to finish");
    }
    struct stat locked {
    }, named{};
    if (::fstat(fd, &locked) != 0 || ::stat(path_.c_str(), &named) != 0 ||
        locked.st_ino != named.st_ino || locked.st_dev != named.st_dev) {
      ::close(fd);  // the holder before us removed it after we opened it
      continue;
    }
    if (!S_ISREG(locked.st_mode)) {
      ::close(fd);
      throw Error("cannot lock output directory '" + dir_ + "': '" + path_ +
                  "' is not a regular file");
    }
    const LockHolder stale = read_holder(fd);
    if (stale.pid > 0)
      spdlog::warn("{}: taking over a stale lock of {} (it no longer holds it)", dir_,
                   holder_text(stale));
    char since[32];
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    ::gmtime_r(&now, &utc);
    std::strftime(since, sizeof since, "%Y-%m-%dT%H:%M:%SZ", &utc);
    std::string text = "pid " + std::to_string(::getpid()) + "\nhost " + this_host() + "\ntool " +
                       tool + "\nsince " + since + "\n";
    if (const pid_t supervisor = unit_supervisor())
      text += "supervisor " + std::to_string(supervisor) + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
      const int err = errno;
      ::unlink(path_.c_str());
      ::close(fd);
      throw Error("cannot write into output directory '" + dir_ + "' (" + std::strerror(err) + ")");
    }
    fd_ = fd;
    return;
  }
  throw Error("cannot lock output directory '" + dir_ + "': its lock file keeps being replaced");
}

DirectoryLock::~DirectoryLock() {
  // Unlinked while still held, so that no one takes a file that is about to vanish.
  ::unlink(path_.c_str());
  ::close(fd_);
}

std::string directory_writer(const std::string& dir) {
  const std::string path = (fs::path(dir) / kLockFile).string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return "";
  struct stat st {};
  std::string writer;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd, LOCK_SH | LOCK_NB) != 0 &&
      errno == EWOULDBLOCK)
    writer = holder_text(read_holder(fd));
  ::close(fd);
  return writer;
}

}  // namespace curio
