// SPDX-License-Identifier: MIT
// curio/engine/host/unit_guard.hpp: a plug-in that ends the process (exit(), abort(), a
// segfault) must not leave a run that looks finished. While a run's units play, an exit hook
// and handlers of the fatal signals name the plug-ins and folds that were running, write each
// one's .error file, remove the results directory's lock file and end the process with exit
// status 3 (some units failed), so that --resume plays those units again. Only _exit() and
// SIGKILL escape it (nothing in the process runs after them). Sanitizer builds keep their own
// signal handlers, which report more.
#pragma once

#include <string>

namespace curio {

/// Arms the guard for one run: `lock_file` is removed if the process ends early; `tool`
/// starts each message. Install once per process; arming again replaces the lock file.
void arm_unit_guard(const std::string& tool, const std::string& lock_file);

/// The run's units are over: an exit from now on is the tool's own.
void disarm_unit_guard();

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
