// SPDX-License-Identifier: MIT
// curio/params.hpp: declared plug-in parameters and the validated values a plug-in receives.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <curio/errors.hpp>

namespace curio {

enum class ParamType : int { boolean = 0, integer, number, string, path };

inline const char* param_type_name(ParamType t) {
  static const char* const names[] = {"boolean", "integer", "number", "string", "path"};
  return names[static_cast<int>(t)];
}

/// One parameter a plug-in accepts under `params:`. The host checks names and types against
/// these before configure() (unknown, missing and mistyped keys are located errors).
/// A spec named kAnyOtherParam lets a plug-in take keys it cannot list in advance (the
/// python policy passes them on to its class): every key no other spec names is accepted,
/// with ParamValue::text its scalar as written (or, for a list or mapping, YAML flow text in
/// which quoted scalars stay quoted), ParamValue::quoted telling a quoted scalar ("12") from
/// a plain one (12), and ParamValue::type string. Its own default and required flag are
/// ignored.
inline constexpr const char* kAnyOtherParam = "*";

struct ParamSpec {
  std::string name;  ///< snake_case key
  ParamType type = ParamType::number;
  std::string default_value;  ///< YAML scalar text used when the key is absent
  bool required = false;      ///< when true, default_value is ignored and the key must be set
  std::string doc;            ///< one line: meaning, units
};

/// A validated parameter value. `where` is "file:line:column" of the YAML value, or
/// "default" when it came from the spec.
struct ParamValue {
  ParamType type = ParamType::number;
  bool boolean = false;
  int64_t integer = 0;
  double number = 0.0;
  std::string text;  ///< the value as written (always set); resolved path for ParamType::path
  std::string where;
  /// The value was a quoted scalar in the file (`"12"`, `'true'`): by YAML's rules a string,
  /// whatever its text looks like. False for plain scalars, lists, mappings and defaults.
  bool quoted = false;
};

/// How a plug-in reports progress: a C-style callback so that no logging library's
/// registry is duplicated inside a shared object.
struct Logger {
  enum Level : int { debug = 1, info = 2, warn = 3, error = 4 };
  void (*sink)(void* context, int level, const char* message) = nullptr;
  void* context = nullptr;

  void log(int level, const std::string& message) const {
    if (sink) sink(context, level, message.c_str());
  }
  void debug_msg(const std::string& m) const { log(debug, m); }
  void info_msg(const std::string& m) const { log(info, m); }
  void warn_msg(const std::string& m) const { log(warn, m); }
};

/// Everything a plug-in is configured with: its name in the experiment, its validated
/// parameters (every declared key is present), a seed and a logger.
class PluginConfig {
 public:
  std::string plugin_name;
  std::string base_dir;   ///< directory relative paths were resolved against
  std::string cache_dir;  ///< a directory the plug-in may write caches into
  uint64_t seed = 0;
  Logger logger;
  std::map<std::string, ParamValue> values;

  bool has(const std::string& key) const { return values.count(key) != 0; }
  const ParamValue& at(const std::string& key) const {
    auto it = values.find(key);
    if (it == values.end())
      throw ConfigError("plug-in '" + plugin_name + "' read undeclared parameter '" + key + "'");
    return it->second;
  }
  /// The getters check the type the spec declared, so that a boolean read as a number (0)
  /// is an error naming the param, not a silent default. get_double also reads an
  /// integer; get_string reads any value as written.
  bool get_bool(const std::string& key) const {
    return typed(key, ParamType::boolean, "get_bool").boolean;
  }
  int64_t get_int(const std::string& key) const {
    return typed(key, ParamType::integer, "get_int").integer;
  }
  double get_double(const std::string& key) const {
    const ParamValue& v = at(key);
    return v.type == ParamType::integer ? v.number
                                        : typed(key, ParamType::number, "get_double").number;
  }
  const std::string& get_string(const std::string& key) const { return at(key).text; }

  /// A ConfigError located at the value of `key`, for semantic checks in configure():
  /// `throw config.error("hidden", "must be positive")`.
  ConfigError error(const std::string& key, const std::string& message) const {
    const std::string where = has(key) ? at(key).where : std::string();
    const std::string text = "params." + key + ": " + message;
    return ConfigError(where.empty() || where == "default" ? text : where + ": " + text);
  }

 private:
  const ParamValue& typed(const std::string& key, ParamType want, const char* getter) const {
    const ParamValue& v = at(key);
    if (v.type == want) return v;
    const auto a = [](ParamType t) {
      return std::string(t == ParamType::integer ? "an " : "a ") + param_type_name(t);
    };
    const char* own = v.type == ParamType::boolean   ? "get_bool"
                      : v.type == ParamType::integer ? "get_int"
                      : v.type == ParamType::number  ? "get_double"
                                                     : "get_string";
    throw ConfigError("plug-in '" + plugin_name + "' read its " + param_type_name(v.type) +
                      " param '" + key + "' with " + getter + "(), which reads " + a(want) +
                      "; declare the param as " + a(want) + " or read it with " + own + "()");
  }
};

}  // namespace curio
