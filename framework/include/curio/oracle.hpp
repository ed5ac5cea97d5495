// SPDX-License-Identifier: MIT
// curio/oracle.hpp: the Oracle plug-in interface.
#pragma once

#include <vector>

#include <curio/params.hpp>
#include <curio/question.hpp>
#include <curio/scene.hpp>

namespace curio {

/// Answers questions from the ground-truth scene graph G^o.
/// One instance per fold; answer() may be called from the fold's thread only.
class Oracle {
 public:
  Oracle() = default;
  Oracle(const Oracle&) = delete;
  Oracle& operator=(const Oracle&) = delete;
  virtual ~Oracle() = default;

  /// Parameters this oracle accepts under `params:` (validated by the host).
  virtual std::vector<ParamSpec> param_specs() const { return {}; }
  /// Called once, before any question, with validated parameters; throw ConfigError.
  virtual void configure(const PluginConfig& config) { (void)config; }
  /// The reply to `question` about `truth`. Must not keep references past the call.
  virtual Answer answer(const Question& question, const Scene& truth) = 0;
};

}  // namespace curio
