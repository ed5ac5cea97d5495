// SPDX-License-Identifier: MIT
// The guard of a run against plug-ins that end the process (curio/engine/host/unit_guard.hpp).
#include <curio/engine/host/unit_guard.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace curio {
namespace {

// Everything the handlers read is written before the slot is marked used, into fixed
// buffers: a signal handler may call only write(2), open(2), unlink(2) and _exit(2).
constexpr int kSlots = 256;
constexpr size_t kText = 1024, kPath = 4096;

struct Slot {
  std::atomic<bool> used{false};
  char what[kText];
  char error_file[kPath];
};

Slot slots[kSlots];
char tool_name[128];
char lock_file[kPath];
std::atomic<bool> armed{false};
std::atomic<bool> ending{false};

void copy_into(char* dst, size_t n, const std::string& src) {
  const size_t k = src.size() < n - 1 ? src.size() : n - 1;
  std::memcpy(dst, src.data(), k);
  dst[k] = '\0';
}

void put(int fd, const char* s) {
  const ssize_t ignored = ::write(fd, s, std::strlen(s));
  (void)ignored;
}

// Says what ended, writes every running unit's .error file, lets go of the directory.
void report_and_release(const char* cause) {
  if (ending.exchange(true)) return;
  for (Slot& s : slots) {
    if (!s.used.load()) continue;
    put(2, tool_name);
    put(2, ": ");
    put(2, s.what);
    put(2, ": ");
    put(2, cause);
    put(2, "; its .error file is written, --resume plays it again\n");
    const int fd = ::open(s.error_file, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      put(fd, "the process ended while this unit played: ");
      put(fd, cause);
      put(fd, " (");
      put(fd, s.what);
      put(fd, ")\n");
      ::close(fd);
    }
  }
  if (lock_file[0]) ::unlink(lock_file);
}

bool any_unit_running() {
  for (const Slot& s : slots)
    if (s.used.load()) return true;
  return false;
}

void on_exit_hook() {
  if (!armed.load() || !any_unit_running()) return;
  report_and_release("it called exit()");
  ::_exit(3);
}

void on_fatal_signal(int sig) {
  if (armed.load()) {
    const char* cause = sig == SIGSEGV   ? "it crashed (SIGSEGV, a segmentation fault)"
                        : sig == SIGBUS  ? "it crashed (SIGBUS)"
                        : sig == SIGFPE  ? "it crashed (SIGFPE, an arithmetic error)"
                        : sig == SIGILL  ? "it crashed (SIGILL, an illegal instruction)"
                                         : "it aborted (SIGABRT)";
    report_and_release(cause);
    ::_exit(3);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kOwnSignalHandlers = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kOwnSignalHandlers = false;
#else
constexpr bool kOwnSignalHandlers = true;
#endif
#else
constexpr bool kOwnSignalHandlers = true;
#endif

std::once_flag installed;
std::mutex slot_mutex;

}  // namespace

void arm_unit_guard(const std::string& tool, const std::string& lock) {
  std::call_once(installed, [] {
    std::atexit(on_exit_hook);
    if (!kOwnSignalHandlers) return;
    struct sigaction action {};
    action.sa_handler = on_fatal_signal;
    sigemptyset(&action.sa_mask);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &action, nullptr);
  });
  copy_into(tool_name, sizeof tool_name, tool);
  copy_into(lock_file, sizeof lock_file, lock);
  ending = false;
  armed = true;
}

void disarm_unit_guard() { armed = false; }

UnitInFlight::UnitInFlight(const std::string& what, const std::string& error_file) {
  // The handler can only open the file: its folder must exist before anything can go wrong.
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(error_file).parent_path(), ec);
  std::lock_guard<std::mutex> lock(slot_mutex);
  for (int i = 0; i < kSlots; ++i)
    if (!slots[i].used.load()) {
      copy_into(slots[i].what, kText, what);
      copy_into(slots[i].error_file, kPath, error_file);
      slots[i].used = true;
      slot_ = i;
      return;
    }
}

UnitInFlight::~UnitInFlight() {
  if (slot_ >= 0) slots[slot_].used = false;
}

}  // namespace curio
