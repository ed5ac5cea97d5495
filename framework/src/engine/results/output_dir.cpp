// SPDX-License-Identifier: MIT
// Output directory rules (curio/engine/results/output_dir.hpp).
#include <curio/engine/results/output_dir.hpp>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include <curio/engine/results/file_util.hpp>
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
  std::string host, tool, since;
};

LockHolder read_holder(const std::string& path) {
  LockHolder h;
  std::ifstream in(path);
  std::string key;
  while (in >> key) {
    if (key == "pid") in >> h.pid;
    else if (key == "host") in >> h.host;
    else if (key == "tool") in >> h.tool;
    else if (key == "since") in >> h.since;
  }
  return h;
}

bool process_is_gone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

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
    case OutputState::empty:
      return;
    case OutputState::owned:
      if (force) return;
      throw Error(option + " '" + dir + "' already holds " + kind +
                  " written by curio; pass --force to replace it, or choose a new directory");
    case OutputState::foreign:
      break;
  }
  if (!fs::is_directory(dir))
    throw Error(option + " '" + dir + "' exists and is not a directory");
  throw Error(option + " '" + dir + "' is not empty and was not written by curio as " + kind +
              " (no " + kOwnerMarker + "); curio never replaces such a directory, even with "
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
  char since[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(since, sizeof since, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::ostringstream text;
  text << "pid " << ::getpid() << "\nhost " << this_host() << "\ntool " << tool << "\nsince "
       << since << "\n";
  // Written under a private name, then hard-linked into place: link() fails when the lock
  // exists, and a reader never sees a lock without its holder's name.
  const std::string tmp = path_ + "." + std::to_string(::getpid());
  for (int attempt = 0; attempt < 2; ++attempt) {
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << text.str();
      out.flush();
      if (!out) {
        fs::remove(tmp, ec);
        throw Error("cannot write into output directory '" + dir_ + "' (" + std::strerror(errno) +
                    ")");
      }
    }
    const int rc = ::link(tmp.c_str(), path_.c_str());
    const int err = errno;
    fs::remove(tmp, ec);
    if (rc == 0) return;
    if (err != EEXIST)
      throw Error("cannot lock output directory '" + dir_ + "': " + std::strerror(err));
    const LockHolder h = read_holder(path_);
    if (attempt == 0 && h.host == this_host() && process_is_gone(h.pid)) {
      spdlog::warn("{}: taking over a stale lock of {} (pid {} on {} since {}, no longer running)",
                   dir_, h.tool.empty() ? "?" : h.tool, h.pid, h.host, h.since);
      fs::remove(path_, ec);
      continue;
    }
    throw Error("output directory '" + dir_ + "' is being written by " +
                (h.tool.empty() ? std::string("another curio tool") : h.tool) + " (pid " +
                std::to_string(h.pid) + " on " + (h.host.empty() ? "?" : h.host) + " since " +
                (h.since.empty() ? "?" : h.since) + "); wait for it to finish, or remove '" +
                path_ + "' if that process is gone");
  }
}

DirectoryLock::~DirectoryLock() {
  std::error_code ec;
  fs::remove(path_, ec);
}

}  // namespace curio
