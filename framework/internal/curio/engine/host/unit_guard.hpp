// SPDX-License-Identifier: MIT
// curio/engine/host/unit_guard.hpp: a plug-in that ends the process (exit(), abort(), a
// segfault) must not leave a run that looks finished. While a run's units play, an exit hook
// and handlers of the fatal signals name the plug-ins and folds that were running, write each
// one's .error file, remove the results directory's lock file and end the process with exit
// status 3 (some units failed), so that --resume plays those units again. _exit() and
// SIGKILL leave nothing in the process to run, so a tool that can runs under a supervisor
// (supervise_units) that sees them from outside. Sanitizer builds keep their own signal
// handlers, which report more.
#pragma once

#include <sys/types.h>

#include <string>

namespace curio {

/// Arms the guard for one run: `lock_file` is removed if the process ends early; `tool`
/// starts each message. Install once per process; arming again replaces the lock file.
void arm_unit_guard(const std::string& tool, const std::string& lock_file);

/// The run's units are over: an exit from now on is the tool's own.
void disarm_unit_guard();

/// Runs the rest of the tool in a child process, watched by this one: an end no hook inside
/// the child sees (_exit(), SIGKILL, the out-of-memory killer) while units play is reported
/// as arm_unit_guard says, from outside. Returns in the child. This process only passes on
/// SIGINT, SIGTERM, SIGHUP and SIGQUIT, waits, and ends with the child's exit status or
/// signal (3 when it reported cut-off units). The child is killed when its supervisor is.
/// Call in main() before any thread starts; CURIO_NO_SUPERVISOR=1 runs without one.
void supervise_units();

/// The supervising process's pid, 0 without one (the lock file records it).
pid_t unit_supervisor();

/// One unit in flight, for as long as the object lives: `what` names it (policy label,
/// dataset, fold and the plug-ins that serve it), `error_file` is its .error file.
class UnitInFlight {
 public:
  UnitInFlight(const std::string& what, const std::string& error_file);
  ~UnitInFlight();
  UnitInFlight(const UnitInFlight&) = delete;
  UnitInFlight& operator=(const UnitInFlight&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace curio
