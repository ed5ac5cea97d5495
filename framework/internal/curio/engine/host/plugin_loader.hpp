// SPDX-License-Identifier: MIT
// curio/engine/host/plugin_loader.hpp: finding, checking and instantiating plug-ins (dlopen).
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/plugin.hpp>

namespace curio {

/// A shared object that passed every check. Copies share the library handle; the library
/// stays loaded while any copy or any instance created from it lives.
struct LoadedPlugin {
  std::string path;
  PluginKind kind = PluginKind::policy;
  std::string name, version, summary, sdk_version, compiler;
  uint32_t abi_version = 0;
  std::shared_ptr<void> library;
  void* (*create)() = nullptr;
  void (*destroy)(void*) = nullptr;
};

/// Deletes an instance with its own module's destroy() and keeps the module loaded until
/// then, so an object never outlives its code.
struct PluginDeleter {
  std::shared_ptr<void> library;
  void (*destroy)(void*) = nullptr;
  template <class T>
  void operator()(T* p) const {
    if (p && destroy) destroy(static_cast<void*>(p));
  }
};
template <class Interface>
using PluginPtr = std::unique_ptr<Interface, PluginDeleter>;

template <class Interface>
struct InterfaceKind;
template <>
struct InterfaceKind<Policy> {
  static constexpr PluginKind value = PluginKind::policy;
};
template <>
struct InterfaceKind<VisualSystem> {
  static constexpr PluginKind value = PluginKind::visual_system;
};
template <>
struct InterfaceKind<Oracle> {
  static constexpr PluginKind value = PluginKind::oracle;
};

/// Opens `path` and checks, in order: the file exists, dlopen succeeds, the entry symbol is
/// there, the ABI version, the PluginInfo size, a non-empty name. Throws PluginLoadError
/// with a message specific to the first failed check.
LoadedPlugin open_plugin(const std::string& path);

/// Throws PluginLoadError unless `plugin` is of `kind`.
void check_plugin_kind(const LoadedPlugin& plugin, PluginKind kind);

/// Creates an instance of a checked plug-in of the right kind.
template <class Interface>
PluginPtr<Interface> instantiate(const LoadedPlugin& plugin) {
  check_plugin_kind(plugin, InterfaceKind<Interface>::value);
  void* raw = nullptr;
  try {
    raw = plugin.create();
  } catch (const std::exception& e) {
    throw PluginError(plugin.name, std::string("constructor threw: ") + e.what());
  } catch (...) {
    throw PluginError(plugin.name, "constructor threw a non-standard exception");
  }
  if (!raw) throw PluginError(plugin.name, "create() returned null");
  return PluginPtr<Interface>(static_cast<Interface*>(raw),
                              PluginDeleter{plugin.library, plugin.destroy});
}

/// Runs `body` (a call into a plug-in) and turns whatever it throws into a curio error that
/// names the plug-in; a ConfigError keeps its location.
template <class F>
decltype(auto) call_plugin(const std::string& plugin, const char* what, F&& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    throw ConfigError(e.what());
  } catch (const PluginError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(plugin, std::string(what) + " threw: " + e.what());
  } catch (...) {
    throw PluginError(plugin, std::string(what) + " threw a non-standard exception");
  }
}

/// A file that looked like a plug-in but was refused, and why.
struct RejectedPlugin {
  std::string path;
  std::string reason;
};

/// Plug-ins found in search directories. Only files named libcurio_*.so are candidates, and
/// a file is opened (dlopen runs its constructors) only when it is needed: find() opens the
/// file curio_add_plugin names libcurio_<policy|vision|oracle>_<name>.so, directory by
/// directory, and scans every candidate only when no such file is the plug-in (an
/// out-of-tree file named otherwise) or to list them. So a stray or broken .so in a search
/// folder cannot affect a run that does not name it.
class PluginRegistry {
 public:
  /// Searches `directories` in order; the first plug-in of a (kind, name) wins.
  explicit PluginRegistry(std::vector<std::string> directories);
  /// CURIO_PLUGIN_PATH (colon-separated), then <exe>/../plugins (build tree), then
  /// <exe>/../lib/curio/plugins (install), then the configured install prefix.
  static std::vector<std::string> default_directories();

  const std::vector<std::string>& directories() const { return directories_; }
  /// Every candidate opened (a full scan): for listings.
  const std::vector<LoadedPlugin>& plugins() const;
  const std::vector<RejectedPlugin>& rejected() const;

  /// The plug-in of `kind` named `name`; PluginLoadError listing what is available
  /// (with a did-you-mean) and where it looked.
  const LoadedPlugin& find(PluginKind kind, const std::string& name) const;
  /// Names of the plug-ins of one kind, sorted (a full scan).
  std::vector<std::string> names(PluginKind kind) const;

 private:
  void scan_all() const;
  std::vector<std::string> directories_;
  std::vector<std::string> candidates_;  ///< libcurio_*.so files, in search order
  // Filled on demand; find() is called while an experiment is bound, on one thread.
  mutable bool scanned_ = false;
  mutable std::vector<LoadedPlugin> plugins_;
  mutable std::vector<RejectedPlugin> rejected_;
  mutable std::deque<LoadedPlugin> direct_;  ///< opened by their conventional file name
};

/// Resolves one experiment slot: by `path` when given, else by registry `name`. The path
/// is used as it is: an experiment file's slot paths were already resolved against the
/// file's folder when it was read (load_experiment), and resolving them again here would
/// prepend that folder twice.
LoadedPlugin resolve_plugin(const PluginRegistry& registry, PluginKind kind,
                            const std::string& name, const std::string& path);

}  // namespace curio
