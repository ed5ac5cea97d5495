// SPDX-License-Identifier: MIT
// curio/plugin_abi.hpp: the C-layout entry record of a plug-in and the registration macros.
#pragma once

#include <cstdint>
#include <type_traits>

#include <curio/version.hpp>

namespace curio {

enum class PluginKind : uint32_t { policy = 1, visual_system = 2, oracle = 3 };

inline const char* plugin_kind_name(PluginKind k) {
  switch (k) {
    case PluginKind::policy: return "policy";
    case PluginKind::visual_system: return "vision";
    case PluginKind::oracle: return "oracle";
  }
  return "unknown";
}

/// What `curio_plugin_entry()` returns. C layout, no library types. The first two fields
/// never move, so any host can read them before trusting the rest.
struct PluginInfo {
  uint32_t abi_version;  ///< CURIO_PLUGIN_ABI_VERSION the plug-in was built with
  uint32_t info_size;    ///< sizeof(PluginInfo) the plug-in was built with
  PluginKind kind;
  const char* name;         ///< registry name, snake_case, non-empty
  const char* version;      ///< the plug-in's own semver
  const char* summary;      ///< one line
  const char* sdk_version;  ///< CURIO_VERSION_STRING at build time
  const char* compiler;     ///< __VERSION__ at build time
  void* (*create)();        ///< new instance, as a pointer to its interface class
  void (*destroy)(void*);   ///< deletes what create() returned
};

}  // namespace curio

/// The symbol every curio plug-in exports, exactly once.
#define CURIO_PLUGIN_ENTRY_SYMBOL "curio_plugin_entry"

// Defines the entry function; a second registration in one shared object is a duplicate
// symbol at link time, which is how "one plug-in per .so" is enforced.
#define CURIO_DETAIL_REGISTER(Interface, Kind, Class, Name, Version, Summary)        \
  static_assert(std::is_base_of<Interface, Class>::value,                            \
                "CURIO_REGISTER: " #Class " must derive publicly from " #Interface); \
  static_assert(std::is_default_constructible<Class>::value,                         \
                "CURIO_REGISTER: " #Class " needs a public default constructor");    \
  extern "C" __attribute__((visibility("default"))) const ::curio::PluginInfo*       \
  curio_plugin_entry() {                                                             \
    static const ::curio::PluginInfo info{                                           \
        CURIO_PLUGIN_ABI_VERSION,                                                    \
        static_cast<uint32_t>(sizeof(::curio::PluginInfo)),                          \
        Kind,                                                                        \
        Name,                                                                        \
        Version,                                                                     \
        Summary,                                                                     \
        CURIO_VERSION_STRING,                                                        \
        __VERSION__,                                                                 \
        []() -> void* { return static_cast<Interface*>(new Class()); },              \
        [](void* p) { delete static_cast<Interface*>(p); }};                         \
    return &info;                                                                    \
  }

/// Registers a question policy: CURIO_REGISTER_POLICY(MyPolicy, "my_policy", "1.0.0", "...")
#define CURIO_REGISTER_POLICY(Class, Name, Version, Summary) \
  CURIO_DETAIL_REGISTER(::curio::Policy, ::curio::PluginKind::policy, Class, Name, Version, Summary)
/// Registers a visual system.
#define CURIO_REGISTER_VISUAL_SYSTEM(Class, Name, Version, Summary)                             \
  CURIO_DETAIL_REGISTER(::curio::VisualSystem, ::curio::PluginKind::visual_system, Class, Name, \
                        Version, Summary)
/// Registers an Oracle.
#define CURIO_REGISTER_ORACLE(Class, Name, Version, Summary) \
  CURIO_DETAIL_REGISTER(::curio::Oracle, ::curio::PluginKind::oracle, Class, Name, Version, Summary)
