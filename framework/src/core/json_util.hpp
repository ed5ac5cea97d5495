// SPDX-License-Identifier: MIT
// core/json_util.hpp: reading JSON files with located errors (byte offset -> line:column for
// syntax errors, a JSON path such as scenes[3].objects[2].color for content errors).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include <curio/errors.hpp>

namespace curio::json_util {

using Json = nlohmann::json;

/// Parses JSON text. A syntax error becomes ConfigError "<source>:<line>:<column>: <what>",
/// the position being the byte where nlohmann's lexer stopped.
Json parse(const std::string& bytes, const std::string& source_name);

/// 1-based line and column of the 0-based byte `offset` of `text` (columns count bytes; an
/// offset past the end is clamped to the end).
std::pair<int, int> line_column(const std::string& text, std::size_t offset);

/// A JSON value's type as messages name it: "null", "boolean", "number", "string", "array",
/// "object".
const char* type_name(const Json& value);

/// A view of one JSON value that knows where it sits, so that every content error can name
/// its place: "<source>: <path>: <message>". The referenced Json must outlive the view.
/// Building a child copies the path string; meant for file parsing, not for hot loops.
class Field {
 public:
  Field(const Json& value, std::string source_name, std::string path = std::string())
      : value_(&value), source_(std::move(source_name)), path_(std::move(path)) {}

  const Json& json() const { return *value_; }
  const std::string& source() const { return source_; }
  /// "" for the document root, else e.g. "scenes[3].objects[2].color".
  const std::string& path() const { return path_; }

  bool is_null() const { return value_->is_null(); }
  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_string() const { return value_->is_string(); }
  bool is_number() const { return value_->is_number(); }

  /// Throw "expected an object/array, got <type>" unless the value has that type.
  const Field& expect_object() const;
  const Field& expect_array() const;

  /// Number of elements of an array (throws unless it is one).
  std::size_t size() const;
  /// Element i of an array (throws unless it is one; i must be < size()).
  Field operator[](std::size_t i) const;
  /// A required member: throws "missing field '<key>'" (and unless this is an object).
  Field at(const std::string& key) const;
  /// An optional member, absent when the key is missing. A JSON null counts as present.
  std::optional<Field> find(const std::string& key) const;
  bool has(const std::string& key) const;

  std::string get_string() const;
  /// Integers; a number with a fractional part or out of range is an error. Floating-point
  /// values that are exactly integral (3.0) are accepted, since some writers emit them.
  int get_int() const;
  std::int64_t get_int64() const;
  double get_double() const;
  bool get_bool() const;

  /// Throws "unknown key '<k>'; known keys: a, b" for a member not in `known`, so that a
  /// misspelt optional key is not silently ignored (for curio's own formats).
  void reject_unknown_keys(std::initializer_list<const char*> known) const;

  /// A ConfigError located at this value: "<source>: <path>: <message>".
  ConfigError error(const std::string& message) const;

 private:
  std::string child_path(const std::string& key) const;

  const Json* value_;
  std::string source_;
  std::string path_;
};

/// Joins names with ", " for "known ...: a, b, c" hints.
template <class Range>
std::string join(const Range& names, const char* separator = ", ") {
  std::string out;
  bool first = true;
  for (const auto& n : names) {
    if (!first) out += separator;
    out += n;
    first = false;
  }
  return out;
}

}  // namespace curio::json_util
