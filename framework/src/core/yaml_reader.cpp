// SPDX-License-Identifier: MIT
// YAML access with located errors (curio/core/yaml_reader.hpp).
#include <curio/core/yaml_reader.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <curio/io/number_text.hpp>

namespace curio {
namespace {

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

// yaml-cpp accepts "0x10" and similar through as<int>(); curio wants plain decimals, and
// wants "1.5" rejected for an integer rather than truncated.
bool parse_integer(const std::string& s, long long& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

// Finite numbers only: no curio setting means anything at infinity, and ".inf" or "1e999"
// as a learning rate would silently stop learning.
bool parse_number(const std::string& s, double& out) {
  const std::optional<double> v = parse_number_text(s);
  if (!v || !std::isfinite(*v)) return false;
  out = *v;
  return true;
}

// Everything a configuration may not hold that yaml-cpp accepts, refused with its place:
// - a key named twice: yaml-cpp keeps both entries, node[key] finds the first while a walk
//   over the map meets the last, so the run would use one value and its record the other;
// - an explicit tag (!!str 12, !custom x): curio reads plain YAML, and a tag would make a
//   value mean what its type-less reading does not say.
// The walk is bounded, so that aliases that fan out (a "billion laughs" document) cannot
// make it run for ever; a curio configuration has a few hundred nodes.
void refuse_loose_nodes(const YAML::Node& node, const std::string& source, long& budget) {
  if (--budget < 0) return;
  const std::string& tag = node.Tag();
  if (!tag.empty() && tag != "?" && tag != "!")
    throw ConfigError(source, node.Mark().line + 1, node.Mark().column + 1,
                      "explicit YAML tag '" + tag +
                          "' is not supported; write the value "
                          "plainly (a string in quotes, a number or boolean without)");
  if (node.IsSequence()) {
    for (const auto& item : node) refuse_loose_nodes(item, source, budget);
  } else if (node.IsMap()) {
    std::vector<std::pair<std::string, YAML::Mark>> seen;
    for (const auto& kv : node) {
      refuse_loose_nodes(kv.first, source, budget);
      if (kv.first.IsScalar()) {
        const std::string key = kv.first.Scalar();
        for (const auto& [k, mark] : seen)
          if (k == key)
            throw ConfigError(source, kv.first.Mark().line + 1, kv.first.Mark().column + 1,
                              "duplicate key '" + key + "' (first at line " +
                                  std::to_string(mark.line + 1) + ", column " +
                                  std::to_string(mark.column + 1) + ")");
        seen.emplace_back(key, kv.first.Mark());
      }
      refuse_loose_nodes(kv.second, source, budget);
    }
  }
}

// A quoted scalar ("12", 'true'; tag "!") is a string: it is not read as a number or a
// boolean. Scalars built in code (sweep values, --set) have no tag and count as plain.
bool plain(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

std::string typed_description(const YAML::Node& n) {
  if (n.IsScalar() && n.Tag() == "!") return "the quoted string " + yaml_describe(n);
  return yaml_describe(n);
}

// Where each document of a YAML stream starts, at most `limit` of them. yaml-cpp 0.7's
// LoadAll() never returns on some invalid streams (a ',' or ']' where a node should start):
// its parser reports an empty document there without consuming the token, and LoadAll asks
// for the next document for ever, growing its list until memory runs out. Counting the
// documents with a bound, and seeing two start at one place, turns that into an error.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> marks;
  void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

std::vector<YAML::Mark> document_starts(const std::string& text, size_t limit) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  while (starts.marks.size() < limit && parser.HandleNextDocument(starts)) {}
  return starts.marks;
}

}  // namespace

YAML::Node load_yaml_string(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    const std::vector<YAML::Mark> starts = document_starts(text, 3);
    for (size_t i = 1; i < starts.size(); ++i)
      if (starts[i].pos == starts[i - 1].pos) {
        const YAML::Mark& m = starts[i];
        const char c = m.pos >= 0 && static_cast<size_t>(m.pos) < text.size() ? text[m.pos] : '?';
        throw ConfigError(source_name, m.line + 1, m.column + 1,
                          std::string("invalid YAML: unexpected '") + c +
                              "' where a value or a key should start");
      }
    // A second document would be read by nobody: the run would silently ignore it.
    if (starts.size() > 1)
      throw ConfigError(source_name, starts[1].line + 1, starts[1].column + 1,
                        "a second YAML document ('---'); a curio file holds one");
    if (!starts.empty()) root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp's marks are 0-based.
    throw ConfigError(source_name, e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg);
  }
  long budget = 100000;
  refuse_loose_nodes(root, source_name, budget);
  return root;
}

YAML::Node load_yaml_file(const std::string& path) {
  // A device or a pipe (/dev/urandom) would be read forever; a configuration is small.
  constexpr std::uintmax_t kMaxBytes = 16u << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw ConfigError(path + ": not a regular file (expected a YAML file)");
  if (!ec && std::filesystem::exists(status) && std::filesystem::file_size(path, ec) > kMaxBytes)
    throw ConfigError(path + ": larger than 16 MiB; not a curio YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return load_yaml_string(buffer.str(), path);
}

namespace {

// Nodes of --set values: (node, option). Bounded, so that a long-lived process (curio.Env,
// the fuzzers) does not grow it without end; an error names its option while it is kept.
struct CommandLineNodes {
  std::mutex mu;
  std::deque<std::pair<YAML::Node, std::string>> nodes;
};
CommandLineNodes& command_line_nodes() {
  static CommandLineNodes n;
  return n;
}
constexpr size_t kMaxCommandLineNodes = 4096;

void collect_nodes(const YAML::Node& node, std::vector<YAML::Node>& out) {
  out.push_back(node);
  if (node.IsMap()) {
    for (const auto& kv : node) {
      out.push_back(kv.first);
      collect_nodes(kv.second, out);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) collect_nodes(item, out);
  }
}

// The option a node came from, or "".
std::string command_line_option(const YAML::Node& node) {
  if (!node.IsDefined()) return "";
  CommandLineNodes& n = command_line_nodes();
  std::lock_guard<std::mutex> lock(n.mu);
  for (auto it = n.nodes.rbegin(); it != n.nodes.rend(); ++it)
    if (it->first.is(node)) return it->second;
  return "";
}

}  // namespace

void note_command_line_nodes(const YAML::Node& value, const std::string& option) {
  std::vector<YAML::Node> all;
  collect_nodes(value, all);
  CommandLineNodes& n = command_line_nodes();
  std::lock_guard<std::mutex> lock(n.mu);
  for (const YAML::Node& node : all) {
    n.nodes.emplace_back(node, option);
    if (n.nodes.size() > kMaxCommandLineNodes) n.nodes.pop_front();
  }
}

std::string yaml_where(const std::string& file, const YAML::Node& node) {
  if (const std::string option = command_line_option(node); !option.empty()) return option;
  if (!node.IsDefined() || node.Mark().is_null()) return file;
  return file + ":" + std::to_string(node.Mark().line + 1) + ":" +
         std::to_string(node.Mark().column + 1);
}

ConfigError yaml_error(const std::string& file, const YAML::Node& node,
                       const std::string& message) {
  if (const std::string option = command_line_option(node); !option.empty())
    return ConfigError(option, 0, 0, message);
  if (!node.IsDefined() || node.Mark().is_null()) return ConfigError(file, 0, 0, message);
  return ConfigError(file, node.Mark().line + 1, node.Mark().column + 1, message);
}

std::string did_you_mean(const std::string& key, const std::vector<std::string>& known) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      size_t diagonal = row[0];
      row[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        const size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    return row[b.size()];
  };
  const std::string* best = nullptr;
  size_t best_d = std::max<size_t>(1, key.size() / 3) + 1;
  for (const auto& k : known) {
    const bool prefix = !key.empty() && (k.rfind(key, 0) == 0 || key.rfind(k, 0) == 0);
    const size_t d = prefix ? 1 : distance(key, k);
    if (d < best_d) best = &k, best_d = d;
  }
  return best ? "; did you mean '" + *best + "'?" : "";
}

bool yaml_is_quoted(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "!"; }

namespace {
// yaml-cpp's own Emitter writes a node's scalars plain where it can, so a quoted "12" comes
// back as the number 12; each scalar is written here in the style it was read in.
void emit_keeping_quotes(YAML::Emitter& out, const YAML::Node& node) {
  if (node.IsMap()) {
    out << YAML::BeginMap;
    for (const auto& kv : node) {
      out << YAML::Key;
      emit_keeping_quotes(out, kv.first);
      out << YAML::Value;
      emit_keeping_quotes(out, kv.second);
    }
    out << YAML::EndMap;
  } else if (node.IsSequence()) {
    out << YAML::BeginSeq;
    for (const auto& item : node) emit_keeping_quotes(out, item);
    out << YAML::EndSeq;
  } else if (yaml_is_quoted(node)) {
    out << YAML::DoubleQuoted << node.Scalar();
  } else {
    out << node;
  }
}
}  // namespace

std::string yaml_flow_text(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  emit_keeping_quotes(out, node);
  return out.c_str();
}

std::string yaml_describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  return "'" + node.Scalar() + "'";
}

std::string yaml_as_string(const std::string& file, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar())
    throw yaml_error(file, n, what + ": expected a string, got " + yaml_describe(n));
  return n.Scalar();
}

long long yaml_as_int(const std::string& file, const YAML::Node& n, const std::string& what) {
  long long v = 0;
  if (!plain(n) || !parse_integer(n.Scalar(), v))
    throw yaml_error(file, n, what + ": expected an integer, got " + typed_description(n));
  return v;
}

double yaml_as_double(const std::string& file, const YAML::Node& n, const std::string& what) {
  double v = 0;
  if (!plain(n) || !parse_number(n.Scalar(), v))
    throw yaml_error(file, n, what + ": expected a finite number, got " + typed_description(n));
  return v;
}

bool yaml_as_bool(const std::string& file, const YAML::Node& n, const std::string& what) {
  if (plain(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
  }
  throw yaml_error(file, n, what + ": expected true or false, got " + typed_description(n));
}

YamlMap::YamlMap(std::string file, YAML::Node node, std::string path,
                 std::vector<std::string> known)
    : file_(std::move(file)),
      node_(std::move(node)),
      path_(std::move(path)),
      known_(std::move(known)) {
  const std::string what = path_.empty() ? "the document" : "'" + path_ + "'";
  if (!node_.IsMap())
    throw yaml_error(file_, node_, what + ": expected a mapping, got " + yaml_describe(node_));
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    bool ok = false;
    for (const auto& k : known_) ok = ok || k == key;
    if (!ok)
      throw yaml_error(file_, kv.first,
                       "unknown key '" + key + "' in " + what + did_you_mean(key, known_) +
                           " (known keys: " + join(known_) + ")");
  }
}

std::string YamlMap::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

// A key written with no value (`seed:` or `seed: ~`) is present: its getter then refuses
// "nothing" rather than falling back to the default the user did not ask for.
bool YamlMap::has(const std::string& key) const { return node_[key].IsDefined(); }

YAML::Node YamlMap::optional(const std::string& key) const {
  if (!has(key)) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

YAML::Node YamlMap::required(const std::string& key) const {
  if (!has(key)) {
    const std::string what = path_.empty() ? "the document" : "'" + path_ + "'";
    throw yaml_error(file_, node_, "missing key '" + key + "' in " + what);
  }
  return node_[key];
}

std::string YamlMap::get_string(const std::string& key) const {
  return yaml_as_string(file_, required(key), key_path(key));
}
std::string YamlMap::get_string(const std::string& key, const std::string& fallback) const {
  return has(key) ? get_string(key) : fallback;
}
long long YamlMap::get_int(const std::string& key) const {
  return yaml_as_int(file_, required(key), key_path(key));
}
long long YamlMap::get_int(const std::string& key, long long fallback) const {
  return has(key) ? get_int(key) : fallback;
}
double YamlMap::get_double(const std::string& key) const {
  return yaml_as_double(file_, required(key), key_path(key));
}
double YamlMap::get_double(const std::string& key, double fallback) const {
  return has(key) ? get_double(key) : fallback;
}
bool YamlMap::get_bool(const std::string& key) const {
  return yaml_as_bool(file_, required(key), key_path(key));
}
bool YamlMap::get_bool(const std::string& key, bool fallback) const {
  return has(key) ? get_bool(key) : fallback;
}

std::vector<std::string> YamlMap::get_string_list(const std::string& key) const {
  const YAML::Node n = required(key);
  if (!n.IsSequence())
    throw yaml_error(file_, n, key_path(key) + ": expected a list, got " + yaml_describe(n));
  std::vector<std::string> out;
  for (size_t i = 0; i < n.size(); ++i)
    out.push_back(yaml_as_string(file_, n[i], key_path(key) + "[" + std::to_string(i) + "]"));
  return out;
}

ConfigError YamlMap::error(const std::string& key, const std::string& message) const {
  const YAML::Node n = has(key) ? node_[key] : node_;
  return yaml_error(file_, n, key_path(key) + ": " + message);
}

}  // namespace curio
