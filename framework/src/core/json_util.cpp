// SPDX-License-Identifier: MIT
// core/json_util.cpp: located JSON reading shared by the scene, question and results parsers.
#include "core/json_util.hpp"

#include <sys/stat.h>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <curio/io/bounded_read.hpp>
#include <fstream>
#include <iterator>
#include <limits>
#include <locale>
#include <sstream>

namespace curio::json_util {

std::pair<int, int> line_column(const std::string& text, std::size_t offset) {
  if (offset > text.size()) offset = text.size();
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return {line, static_cast<int>(offset - line_start) + 1};
}

namespace {

// nlohmann's what() reads "[json.exception.parse_error.101] parse error at line 1, column 5:
// syntax error ..."; the position is replaced by ours, so keep only the part after it.
std::string parse_error_reason(const char* what) {
  std::string s = what;
  const std::size_t p = s.find("parse error");
  if (p != std::string::npos) {
    const std::size_t colon = s.find(": ", p);
    if (colon != std::string::npos) return s.substr(colon + 2);
  }
  const std::size_t bracket = s.find("] ");
  return bracket != std::string::npos ? s.substr(bracket + 2) : s;
}

}  // namespace

Json parse(const std::string& bytes, const std::string& source_name) {
  try {
    return Json::parse(bytes);
  } catch (const Json::parse_error& e) {
    // e.byte counts the bytes read including the offending one, so the offending byte is at
    // 0-based offset byte - 1.
    const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    const auto [line, column] = line_column(bytes, offset);
    throw ConfigError(source_name, line, column, parse_error_reason(e.what()));
  } catch (const Json::exception& e) {
    // A number beyond double's range ("number overflow parsing '1e400'") carries no
    // position: locate the first occurrence of the quoted token.
    const std::string what = e.what();
    const std::size_t a = what.find('\''), b = what.rfind('\'');
    if (a != std::string::npos && b > a + 1) {
      const std::string token = what.substr(a + 1, b - a - 1);
      const std::size_t at = bytes.find(token);
      if (at != std::string::npos) {
        const auto [line, column] = line_column(bytes, at);
        throw ConfigError(source_name, line, column,
                          "number " + token + " is beyond the range of a double");
      }
    }
    throw ConfigError(source_name, 0, 0, parse_error_reason(e.what()));
  }
}

const char* type_name(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "number";
    case Json::value_t::string: return "string";
    case Json::value_t::array: return "array";
    case Json::value_t::object: return "object";
    default: return "unsupported value";
  }
}

ConfigError Field::error(const std::string& message) const {
  return ConfigError(source_, 0, 0, path_.empty() ? message : path_ + ": " + message);
}

const Field& Field::expect_object() const {
  if (!value_->is_object())
    throw error(std::string("expected an object, got ") + type_name(*value_));
  return *this;
}

const Field& Field::expect_array() const {
  if (!value_->is_array()) throw error(std::string("expected an array, got ") + type_name(*value_));
  return *this;
}

std::size_t Field::size() const {
  expect_array();
  return value_->size();
}

Field Field::operator[](std::size_t i) const {
  expect_array();
  if (i >= value_->size())
    throw error("index " + std::to_string(i) + " out of range (size " +
                std::to_string(value_->size()) + ")");
  return Field((*value_)[i], source_, path_ + "[" + std::to_string(i) + "]");
}

std::string Field::child_path(const std::string& key) const {
  // Keys that are not plain identifiers are quoted so that the path stays unambiguous.
  bool plain = !key.empty();
  for (char c : key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) plain = false;
  if (!plain) return path_ + "[\"" + key + "\"]";
  return path_.empty() ? key : path_ + "." + key;
}

std::optional<Field> Field::find(const std::string& key) const {
  expect_object();
  auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return Field(*it, source_, child_path(key));
}

bool Field::has(const std::string& key) const {
  expect_object();
  return value_->contains(key);
}

Field Field::at(const std::string& key) const {
  std::optional<Field> f = find(key);
  if (!f) throw error("missing field '" + key + "'");
  return *f;
}

std::string Field::get_string() const {
  if (!value_->is_string())
    throw error(std::string("expected a string, got ") + type_name(*value_));
  return value_->get<std::string>();
}

std::int64_t Field::get_int64() const {
  if (value_->is_number_integer()) {
    if (value_->is_number_unsigned() &&
        value_->get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw error("integer out of range");
    return value_->get<std::int64_t>();
  }
  if (value_->is_number_float()) {
    const double d = value_->get<double>();
    // 2^63 is exactly representable, so the range test is exact.
    if (std::floor(d) == d && d >= -9223372036854775808.0 && d < 9223372036854775808.0)
      return static_cast<std::int64_t>(d);
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << "expected an integer, got number " << d;
    throw error(s.str());
  }
  throw error(std::string("expected an integer, got ") + type_name(*value_));
}

int Field::get_int() const {
  const std::int64_t v = get_int64();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw error("integer " + std::to_string(v) + " out of range");
  return static_cast<int>(v);
}

double Field::get_double() const {
  if (!value_->is_number())
    throw error(std::string("expected a number, got ") + type_name(*value_));
  const double d = value_->get<double>();
  // JSON has no infinities; a literal beyond double's range (1e400) parses as one.
  if (!std::isfinite(d)) throw error("number out of range");
  return d;
}

bool Field::get_bool() const {
  if (!value_->is_boolean())
    throw error(std::string("expected a boolean, got ") + type_name(*value_));
  return value_->get<bool>();
}

void Field::reject_unknown_keys(std::initializer_list<const char*> known) const {
  expect_object();
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool ok = false;
    for (const char* k : known)
      if (it.key() == k) ok = true;
    if (!ok) throw error("unknown key '" + it.key() + "'; known keys: " + join(known));
  }
}

}  // namespace curio::json_util
