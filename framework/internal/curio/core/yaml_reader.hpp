// SPDX-License-Identifier: MIT
// curio/core/yaml_reader.hpp: YAML access where every violation is a located ConfigError.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <curio/errors.hpp>

namespace curio {

/// Parses a YAML file; syntax errors and a missing file become located ConfigErrors.
YAML::Node load_yaml_file(const std::string& path);
/// Parses YAML text; `source_name` stands in for the file name in messages.
YAML::Node load_yaml_string(const std::string& text, const std::string& source_name);

/// "file:line:column" (1-based) of a node, or just the file when the node has no mark. A
/// node given on the command line (note_command_line_nodes) is "--set OPTION" instead: its
/// marks are columns of the option's text, not of the file.
std::string yaml_where(const std::string& file, const YAML::Node& node);
ConfigError yaml_error(const std::string& file, const YAML::Node& node, const std::string& message);

/// Records `value` and every node under it as given by the command-line option `option`
/// (e.g. "--set policies=[...]"), so that errors about them name the option. The most
/// recent 4096 nodes are kept.
void note_command_line_nodes(const YAML::Node& value, const std::string& option);

/// Whether a scalar was written in quotes ("12", 'true'): YAML's string, whatever it looks like.
bool yaml_is_quoted(const YAML::Node& node);

/// A node written back as one line of YAML flow text ("[1, \"12\", {a: b}]"): scalars quoted
/// in the file stay quoted, so that reading the text again gives every value its type.
std::string yaml_flow_text(const YAML::Node& node);

/// The YAML type of a node in words ("a mapping", "a list", "'abc'", "nothing").
std::string yaml_describe(const YAML::Node& node);

/// "; did you mean 'folds'?" when one of `known` is a likely misspelling of `key` (edit
/// distance at most a third of its length, at least 1; or one is a prefix of the other),
/// else "".
std::string did_you_mean(const std::string& key, const std::vector<std::string>& known);

/// A mapping whose keys are checked against a known list on construction:
/// "f.yaml:3:5: unknown key 'fold' in 'protocol'; known keys: folds, rounds".
/// `path` is the dotted key path of the mapping ("" for the document root).
class YamlMap {
 public:
  YamlMap(std::string file, YAML::Node node, std::string path, std::vector<std::string> known);

  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  /// Dotted path of a key of this mapping ("protocol.folds").
  std::string key_path(const std::string& key) const;

  bool has(const std::string& key) const;
  /// The value of a key that must be present.
  YAML::Node required(const std::string& key) const;
  /// The value, or an undefined node when absent.
  YAML::Node optional(const std::string& key) const;

  std::string get_string(const std::string& key) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  long long get_int(const std::string& key) const;
  long long get_int(const std::string& key, long long fallback) const;
  double get_double(const std::string& key) const;
  double get_double(const std::string& key, double fallback) const;
  bool get_bool(const std::string& key) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::vector<std::string> get_string_list(const std::string& key) const;

  /// A located error at `key`'s value (or at the mapping when the key is absent).
  ConfigError error(const std::string& key, const std::string& message) const;

 private:
  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> known_;
};

/// Scalar conversions with located errors ("expected an integer, got 'ten'").
std::string yaml_as_string(const std::string& file, const YAML::Node& n, const std::string& what);
long long yaml_as_int(const std::string& file, const YAML::Node& n, const std::string& what);
double yaml_as_double(const std::string& file, const YAML::Node& n, const std::string& what);
bool yaml_as_bool(const std::string& file, const YAML::Node& n, const std::string& what);

}  // namespace curio
