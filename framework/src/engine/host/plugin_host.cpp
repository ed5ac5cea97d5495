// SPDX-License-Identifier: MIT
// Binding experiment slots to plug-ins (curio/engine/host/plugin_host.hpp).
#include <curio/engine/host/plugin_host.hpp>

#include <deque>
#include <mutex>
#include <set>

#include <spdlog/spdlog.h>

#include <curio/core/yaml_reader.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace {

void log_sink(void* context, int level, const char* message) {
  const std::string& name = *static_cast<const std::string*>(context);
  auto logger = spdlog::get("curio.plugin");
  if (!logger) logger = spdlog::default_logger();
  switch (level) {
    case Logger::debug: logger->debug("{}: {}", name, message); break;
    case Logger::warn: logger->warn("{}: {}", name, message); break;
    case Logger::error: logger->error("{}: {}", name, message); break;
    default: logger->info("{}: {}", name, message); break;
  }
}

}  // namespace

Logger plugin_logger(const std::string& plugin_name) {
  // Names live as long as the process; a deque never moves its elements.
  static std::mutex mutex;
  static std::deque<std::string> names;
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& n : names)
    if (n == plugin_name) return Logger{&log_sink, const_cast<std::string*>(&n)};
  names.push_back(plugin_name);
  return Logger{&log_sink, &names.back()};
}

BoundPlugin::BoundPlugin(const PluginRegistry& registry, PluginKind kind, const PluginSlot& slot,
                         const std::string& slot_path, const std::string& base_dir,
                         const std::string& cache_dir)
    : slot_(slot), slot_path_(slot_path), base_dir_(base_dir), cache_dir_(cache_dir) {
  try {
    plugin_ = resolve_plugin(registry, kind, slot.type, slot.path);
  } catch (const PluginLoadError& e) {
    throw PluginLoadError(
        e.path(), (slot.where.empty() ? "" : slot.where + ": ") + slot_path + ": " + e.what());
  }
  std::vector<ParamSpec> specs;
  switch (kind) {
    case PluginKind::policy:
      specs = call_plugin(plugin_.name, "param_specs",
                          [&] { return instantiate<Policy>(plugin_)->param_specs(); });
      break;
    case PluginKind::oracle:
      specs = call_plugin(plugin_.name, "param_specs",
                          [&] { return instantiate<Oracle>(plugin_)->param_specs(); });
      break;
    case PluginKind::visual_system:
      specs = call_plugin(plugin_.name, "param_specs",
                          [&] { return instantiate<VisualSystem>(plugin_)->param_specs(); });
      break;
  }
  check_own_specs(specs);
  values_ = validate_params(specs, slot.params, slot.file, slot_path + ".params", base_dir);
}

// What the plug-in declares is its own: a default that is not of its type, or a name given
// twice, is the plug-in's fault and is reported as such, not at a line of the experiment.
void BoundPlugin::check_own_specs(const std::vector<ParamSpec>& specs) const {
  std::set<std::string> names;
  for (const ParamSpec& s : specs) {
    if (!names.insert(s.name).second)
      throw PluginError(plugin_.name, "declares its param '" + s.name + "' twice");
    if (s.required || s.name == kAnyOtherParam) continue;
    const YAML::Node d(s.default_value);
    const std::string what = "its own default for '" + s.name + "'";
    try {
      switch (s.type) {
        case ParamType::boolean: yaml_as_bool(plugin_.name, d, what); break;
        case ParamType::integer: yaml_as_int(plugin_.name, d, what); break;
        case ParamType::number: yaml_as_double(plugin_.name, d, what); break;
        case ParamType::string:
        case ParamType::path: break;
      }
    } catch (const ConfigError&) {
      throw PluginError(plugin_.name, "declares the default '" + s.default_value + "' for its " +
                                          param_type_name(s.type) + " param '" + s.name +
                                          "', which is not a " + param_type_name(s.type) +
                                          " (a fault of the plug-in, not of the experiment file)");
    }
  }
}

PluginConfig BoundPlugin::config(uint64_t seed) const {
  PluginConfig c;
  c.plugin_name = plugin_.name;
  c.base_dir = base_dir_;
  c.cache_dir = cache_dir_;
  c.seed = seed;
  c.logger = plugin_logger(plugin_.name);
  c.values = values_;
  return c;
}

PluginPtr<Policy> BoundPlugin::make_policy(uint64_t seed) const {
  auto p = instantiate<Policy>(plugin_);
  const PluginConfig c = config(seed);
  call_plugin(plugin_.name, "configure", [&] { p->configure(c); });
  return p;
}

PluginPtr<Oracle> BoundPlugin::make_oracle(uint64_t seed) const {
  auto p = instantiate<Oracle>(plugin_);
  const PluginConfig c = config(seed);
  call_plugin(plugin_.name, "configure", [&] { p->configure(c); });
  return p;
}

PluginPtr<VisualSystem> BoundPlugin::make_vision(uint64_t seed,
                                                 const AttributeSchema& schema) const {
  auto p = instantiate<VisualSystem>(plugin_);
  const PluginConfig c = config(seed);
  call_plugin(plugin_.name, "configure", [&] { p->configure(c, schema); });
  return p;
}

}  // namespace curio
