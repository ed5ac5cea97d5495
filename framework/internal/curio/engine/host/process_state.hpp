// SPDX-License-Identifier: MIT
// curio/engine/host/process_state.hpp: the process-wide settings a plug-in can change
// under the host's feet. curio's own output does not depend on them (numbers go through
// curio/io/number_text.hpp, result paths are absolute before any plug-in runs), but a
// plug-in that changes one still changes what the other plug-ins of the run see, so the
// host puts it back after each unit and says which plug-ins were running.
#pragma once

#include <string>

namespace curio {

/// The C locale (setlocale), the C++ global locale and the working directory, as they were
/// when captured.
class ProcessState {
 public:
  /// The state now.
  static ProcessState capture();

  /// Puts back whatever differs from this capture. Returns what had changed, as a phrase
  /// ("the locale (LC_ALL was 'C', now 'de_DE.UTF-8')"); empty when nothing had.
  std::string restore() const;

 private:
  std::string c_locale_, cxx_locale_, cwd_;
};

}  // namespace curio
