// SPDX-License-Identifier: MIT
// The guard of a run against plug-ins that end the process (curio/engine/host/unit_guard.hpp).
#include <curio/engine/host/unit_guard.hpp>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <new>
#include <string>

#include <curio/engine/config/tool.hpp>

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

// What the handlers read, in one block: in this process's memory, or in memory shared with
// the supervisor (supervise_units), which reads it after the process ended.
struct GuardState {
  Slot slots[kSlots];
  char tool_name[128];
  char lock_file[kPath];
  std::atomic<bool> armed{false};
  std::atomic<bool> ending{false};  ///< the end is reported, or is the tool's own (interrupt)
};
static_assert(std::atomic<bool>::is_always_lock_free, "the flags are shared between processes");

GuardState own_state;
GuardState* g = &own_state;
pid_t supervisor_pid = 0;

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
  if (g->ending.exchange(true)) return;
  for (Slot& s : g->slots) {
    if (!s.used.load()) continue;
    put(2, g->tool_name);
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
  if (g->lock_file[0]) ::unlink(g->lock_file);
}

bool any_unit_running() {
  for (const Slot& s : g->slots)
    if (s.used.load()) return true;
  return false;
}

void on_exit_hook() {
  if (!g->armed.load() || !any_unit_running()) return;
  report_and_release("it called exit()");
  ::_exit(3);
}

void on_fatal_signal(int sig) {
  if (g->armed.load()) {
    const char* cause = sig == SIGSEGV  ? "it crashed (SIGSEGV, a segmentation fault)"
                        : sig == SIGBUS ? "it crashed (SIGBUS)"
                        : sig == SIGFPE ? "it crashed (SIGFPE, an arithmetic error)"
                        : sig == SIGILL ? "it crashed (SIGILL, an illegal instruction)"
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

// An interrupt (Ctrl-C, SIGTERM) ends the run by the tool's own choice: no unit is blamed.
void interrupt_is_ours() { g->ending = true; }

// The supervisor's whole life: pass on what a user sends, wait, and end as the run did.
pid_t child_pid = 0;
void forward_signal(int sig) {
  if (child_pid > 0) ::kill(child_pid, sig);
}

std::string cause_of(int status) {
  if (WIFEXITED(status))
    return "it ended the process with _exit(" + std::to_string(WEXITSTATUS(status)) + ")";
  const int sig = WTERMSIG(status);
  if (sig == SIGKILL)
    return "the process was killed (SIGKILL: by another process, or by the kernel when memory "
           "ran out)";
  const char* name = ::sigabbrev_np(sig);
  return std::string("the process was killed by SIG") + (name ? name : std::to_string(sig).c_str());
}

[[noreturn]] void supervise(pid_t child) {
  child_pid = child;
  struct sigaction action {};
  action.sa_handler = forward_signal;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) ::sigaction(sig, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    if (errno != EINTR) ::_exit(70);
  // Units were in flight and nothing in the child reported the end: it came from outside
  // every hook (_exit, SIGKILL). Say so, write their .error files, free the directory.
  if (g->armed.load() && any_unit_running() && !g->ending.load()) {
    report_and_release(cause_of(status).c_str());
    ::_exit(3);
  }
  if (WIFEXITED(status)) ::_exit(WEXITSTATUS(status));
  const int sig = WTERMSIG(status);
  std::signal(sig, SIG_DFL);
  ::raise(sig);
  ::_exit(128 + sig);
}

}  // namespace

void supervise_units() {
  if (supervisor_pid != 0 || std::getenv("CURIO_NO_SUPERVISOR")) return;
  void* shared = ::mmap(nullptr, sizeof(GuardState), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) return;  // the hooks inside the process still work
  g = new (shared) GuardState();
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child < 0) {
    g = &own_state;
    return;
  }
  if (child > 0) supervise(child);
  // The run dies with its supervisor (kill -9 of the pid a user sees stops the run).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);
  supervisor_pid = parent;
}

pid_t unit_supervisor() { return supervisor_pid; }

void arm_unit_guard(const std::string& tool, const std::string& lock) {
  std::call_once(installed, [] {
    std::atexit(on_exit_hook);
    if (!kOwnSignalHandlers) return;
    struct sigaction action {};
    action.sa_handler = on_fatal_signal;
    sigemptyset(&action.sa_mask);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &action, nullptr);
  });
  set_interrupt_hook(interrupt_is_ours);
  copy_into(g->tool_name, sizeof g->tool_name, tool);
  copy_into(g->lock_file, sizeof g->lock_file, lock);
  g->ending = false;
  g->armed = true;
}

void disarm_unit_guard() { g->armed = false; }

UnitInFlight::UnitInFlight(const std::string& what, const std::string& error_file) {
  // The handler can only open the file: its folder must exist before anything can go wrong.
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(error_file).parent_path(), ec);
  std::lock_guard<std::mutex> lock(slot_mutex);
  for (int i = 0; i < kSlots; ++i)
    if (!g->slots[i].used.load()) {
      copy_into(g->slots[i].what, kText, what);
      copy_into(g->slots[i].error_file, kPath, error_file);
      g->slots[i].used = true;
      slot_ = i;
      return;
    }
}

UnitInFlight::~UnitInFlight() {
  if (slot_ >= 0) g->slots[slot_].used = false;
}

}  // namespace curio
