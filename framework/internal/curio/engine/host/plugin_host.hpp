// SPDX-License-Identifier: MIT
// curio/engine/host/plugin_host.hpp: an experiment slot bound to a checked plug-in, with its
// validated parameters, ready to hand out configured instances (one per fold).
#pragma once

#include <memory>
#include <string>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/host/plugin_params.hpp>

namespace curio {

/// Routes a plug-in's Logger to the spdlog logger "curio.plugin", prefixed with its name.
Logger plugin_logger(const std::string& plugin_name);

class BoundPlugin {
 public:
  /// Resolves the slot (type or path), creates one instance to read its ParamSpecs and
  /// validates `slot.params` against them; throws located errors.
  BoundPlugin(const PluginRegistry& registry, PluginKind kind, const PluginSlot& slot,
              const std::string& slot_path, const std::string& base_dir,
              const std::string& cache_dir);

  const LoadedPlugin& plugin() const { return plugin_; }
  const PluginSlot& slot() const { return slot_; }
  const std::string& name() const { return plugin_.name; }
  /// The configuration every instance receives (seed set per instance).
  PluginConfig config(uint64_t seed) const;

  PluginPtr<Policy> make_policy(uint64_t seed) const;
  PluginPtr<Oracle> make_oracle(uint64_t seed) const;
  PluginPtr<VisualSystem> make_vision(uint64_t seed, const AttributeSchema& schema) const;

 private:
  /// Refuses the plug-in's own declarations (a duplicate param name, a default not of its
  /// type) with a PluginError naming it.
  void check_own_specs(const std::vector<ParamSpec>& specs) const;

  LoadedPlugin plugin_;
  PluginSlot slot_;
  std::string slot_path_;
  std::map<std::string, ParamValue> values_;
  std::string base_dir_, cache_dir_;
};

}  // namespace curio
