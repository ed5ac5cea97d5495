// SPDX-License-Identifier: MIT
// curio/engine/config/run_errors.hpp: how a run ends without its results, beside the SDK's
// errors (curio/errors.hpp). run_tool (config/tool.hpp) maps each to its exit code.
#pragma once

#include <curio/errors.hpp>

namespace curio {

/// A run that went through but produced nothing usable (every fold failed): exit code
/// kExitRunFailed, not kExitBadInput.
class RunFailed : public Error {
 public:
  using Error::Error;
};

/// A run stopped through RunOptions::stop (curio.run's Ctrl-C). Every fold written is whole;
/// `resume` continues.
class RunInterrupted : public Error {
 public:
  using Error::Error;
};

}  // namespace curio
