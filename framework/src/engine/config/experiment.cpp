// SPDX-License-Identifier: MIT
// Experiment files: extends, old section names, --set overrides, then the field tables
// (experiment_fields.cpp) read and check the document (curio/engine/config/experiment.hpp).
#include <curio/engine/config/experiment.hpp>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include <spdlog/spdlog.h>

#include "experiment_fields.hpp"

namespace curio {

const char* dialog_end_name(DialogEnd d) {
  switch (d) {
    case DialogEnd::budget: return "budget";
    case DialogEnd::all_known: return "all_known";
    case DialogEnd::all_confirmed: return "all_confirmed";
  }
  return "all_known";
}

namespace fs = std::filesystem;
namespace {

// Validation derives its known-key lists from the tables; so do --set and KEYS.md.
std::vector<std::string> children(const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& k : experiment_keys()) {
    const std::string& p = k.path;
    if (prefix.empty()) {
      if (p.find('.') == std::string::npos) out.push_back(p);
    } else if (p.rfind(prefix + ".", 0) == 0) {
      const std::string rest = p.substr(prefix.size() + 1);
      if (rest.find('.') == std::string::npos) out.push_back(rest);
    }
  }
  return out;
}

const ExperimentKey* find_key(const std::string& pattern) {
  for (const auto& k : experiment_keys())
    if (pattern == k.path) return &k;
  return nullptr;
}

std::vector<std::string> split_dots(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

// At most 9 digits: every index fits an int, and stoul cannot overflow.
bool is_index(const std::string& s) {
  return !s.empty() && s.size() <= 9 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The key-table pattern of a concrete dotted key ("datasets.real.path" -> "datasets.*.path").
// A section's old name stands for its new one.
std::string pattern_of(const std::vector<std::string>& parts) {
  std::string p;
  for (size_t i = 0; i < parts.size(); ++i) {
    std::string part = i == 0 ? current_section_name(parts[0]) : parts[i];
    if (i == 1 && parts[0] == "datasets") part = "*";
    p += (i ? "." : "") + part;
  }
  return p;
}

std::string join_keys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// Checks an override's value against the key table, so that a bad --set fails with the
// option in the message rather than a location in the file.
void check_override_type(const std::string& option, const std::vector<std::string>& parts,
                         const YAML::Node& value) {
  const ExperimentKey* key = find_key(pattern_of(parts));
  if (!key) {
    // A key the schema does not know, in a section whose keys it lists, is a typo in the
    // override: say so with the option, not with the file the override was applied to.
    // Plug-in params and list items are checked later, against their specs.
    const std::string parent =
        parts.size() > 1 ? pattern_of({parts.begin(), parts.end() - 1}) : std::string();
    const ExperimentKey* section = parent.empty() ? nullptr : find_key(parent);
    if (parent.empty() || (section && section->type == "mapping")) {
      const std::vector<std::string> known = children(parent);
      if (!known.empty() && std::find(known.begin(), known.end(), parts.back()) == known.end())
        throw ConfigError(
            "--set " + option + ": unknown key '" + parts.back() + "'" +
            (parent.empty()
                 ? std::string()
                 : " in '" + option.substr(0, option.rfind('.', option.find('='))) + "'") +
            did_you_mean(parts.back(), known) + " (known keys: " + join_keys(known) + ")");
    }
    return;
  }
  const std::string type = key->type;
  const std::string where = "--set " + option;
  try {
    if (type == "integer") yaml_as_int(where, value, parts.back());
    if (type == "number") yaml_as_double(where, value, parts.back());
    if (type == "boolean") yaml_as_bool(where, value, parts.back());
    if (type == "string" || type == "path") yaml_as_string(where, value, parts.back());
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": expected " +
                      (type == "integer"   ? std::string("an integer")
                       : type == "number"  ? std::string("a finite number")
                       : type == "boolean" ? std::string("true or false")
                                           : std::string("a string")) +
                      ", got " + yaml_describe(value));
  }
}

// A renamed section keeps the spelling the document already uses, so that --set takes the
// old and the new name alike and never adds a second spelling of one section.
std::string section_spelling(const YAML::Node& root, const std::string& key) {
  const std::string current = current_section_name(key);
  if (root[current].IsDefined()) return current;
  for (const auto& r : renamed_sections())
    if (current == r.name && root[r.old_name].IsDefined()) return r.old_name;
  return key;
}

void apply_override(YAML::Node& root, const std::string& option) {
  const size_t eq = option.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + option + ": expected key=value (e.g. protocol.folds=2)");
  const std::string key = option.substr(0, eq);
  const std::string text = option.substr(eq + 1);
  std::vector<std::string> parts = split_dots(key);
  parts[0] = section_spelling(root, parts[0]);
  YAML::Node value;
  // Lists and mappings are written in YAML flow style; a plain scalar stays a string node
  // without a file mark, so errors about it name the option instead of a line.
  if (!text.empty() && (text.front() == '[' || text.front() == '{')) {
    value = load_yaml_string(text, "--set " + option);
    // Its marks are columns of the option, not lines of the file: errors name the option.
    note_command_line_nodes(value, "--set " + option);
  } else {
    value = YAML::Node(text);
  }
  check_override_type(option, parts, value);
  // yaml-cpp's operator[] on a non-const node creates missing maps, which we want: the
  // validator then reports unknown keys against the known ones.
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    if (cur.IsSequence()) {
      if (!is_index(parts[i]) || std::stoul(parts[i]) >= cur.size())
        throw ConfigError("--set " + option + ": '" + parts[i] + "' is not an index of '" +
                          key.substr(0, key.find(parts[i]) - 1) + "' (it has " +
                          std::to_string(cur.size()) + " items)");
      chain.push_back(cur[std::stoul(parts[i])]);
    } else {
      if (cur.IsScalar())
        throw ConfigError("--set " + option + ": '" + parts[i - 1] + "' is a value, not a mapping");
      chain.push_back(cur[parts[i]]);
    }
  }
  YAML::Node parent = chain.back();
  if (parent.IsScalar())
    throw ConfigError("--set " + option + ": '" + key.substr(0, key.rfind('.')) + "' is a value (" +
                      parent.Scalar() + "), not a mapping with keys");
  if (parent.IsSequence()) {
    if (!is_index(parts.back()) || std::stoul(parts.back()) >= parent.size())
      throw ConfigError("--set " + option + ": '" + parts.back() + "' is not a list index");
    parent[std::stoul(parts.back())] = value;
  } else {
    parent[parts.back()] = value;
  }
}

std::shared_ptr<spdlog::logger> config_log() {
  auto l = spdlog::get("curio.engine");
  return l ? l : spdlog::default_logger();
}

// Once per file and old name in a process: a sweep reads its file once per value.
void warn_old_name(const std::string& file, const YAML::Node& key, const RenamedSection& r) {
  static std::mutex mutex;
  static std::set<std::string> warned;
  std::lock_guard<std::mutex> lock(mutex);
  if (!warned.insert(file + "\n" + r.old_name).second) return;
  config_log()->warn("{}: '{}:' is the old name of '{}:'; it is read as that, rename it",
                     yaml_where(file, key), r.old_name, r.name);
}

// Checks one file's own top level for sections under their old names: both names of one
// section are an error, an old name alone a warning.
void check_section_names(const std::string& file, const YAML::Node& root) {
  for (const auto& r : renamed_sections()) {
    if (!root[r.old_name].IsDefined()) continue;
    for (const auto& kv : root) {
      if (kv.first.Scalar() != r.old_name) continue;
      if (root[r.name].IsDefined())
        throw yaml_error(file, kv.first,
                         std::string("'") + r.old_name + "' and '" + r.name +
                             "' are the old and the new name of one section; "
                             "keep only '" +
                             r.name + "'");
      warn_old_name(file, kv.first, r);
    }
  }
}

// Sets a top-level key of `map`, replacing the key of the same section under either name in
// its place (the order of the document is part of its computation hash).
void set_section(YAML::Node& map, const std::string& key, const YAML::Node& value) {
  const std::string current = current_section_name(key);
  YAML::Node out(YAML::NodeType::Map);
  bool replaced = false;
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    const bool same = current_section_name(k) == current;
    out[same ? key : k] = same ? value : kv.second;
    replaced = replaced || same;
  }
  if (!replaced) out[key] = value;
  map = out;
}

// extends: the base's top-level keys, each replaced whole by the child's.
YAML::Node apply_extends(Experiment& e, const YAML::Node& root) {
  const std::string& path = e.file;
  const std::string base_rel = yaml_as_string(path, root["extends"], "extends");
  const std::string base_path = (fs::path(e.base_dir) / base_rel).lexically_normal().string();
  std::error_code ec;  // a name too long or a loop of links is the user's error, not a crash
  const bool there = fs::exists(base_path, ec);
  if (ec)
    throw yaml_error(path, root["extends"],
                     "extends: cannot read '" + base_path + "': " + ec.message());
  if (!there) throw yaml_error(path, root["extends"], "extends: no such file '" + base_path + "'");
  YAML::Node base = load_yaml_file(base_path);
  e.extends_file = base_path;
  if (!base.IsMap()) throw yaml_error(base_path, base, "expected a mapping at the top");
  if (base["extends"].IsDefined())
    throw yaml_error(base_path, base["extends"],
                     "extends: a base file cannot extend another (one level only)");
  check_section_names(base_path, base);
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& kv : base) merged[kv.first.Scalar()] = kv.second;
  for (const auto& kv : root)
    if (kv.first.Scalar() != "extends") set_section(merged, kv.first.Scalar(), kv.second);
  return merged;
}

// The document with every section under its current name, for the manifest.
YAML::Node with_current_names(const YAML::Node& root) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : root) out[current_section_name(kv.first.Scalar())] = kv.second;
  return out;
}

// The document's known keys, a renamed section spelled as this document spells it.
std::vector<std::string> document_keys(const YAML::Node& root) {
  std::vector<std::string> keys = experiment_document().keys();
  for (std::string& k : keys) k = section_spelling(root, k);
  return keys;
}

std::vector<ExperimentKey> keys_of_tables() {
  std::vector<ExperimentKey> out;
  for (const FieldDoc& d : experiment_document().docs())
    out.push_back({d.key, d.type, d.default_text, d.doc, d.affects_results});
  return out;
}

}  // namespace

const std::vector<ExperimentKey>& experiment_keys() {
  static const std::vector<ExperimentKey> keys = keys_of_tables();
  return keys;
}

std::string experiment_keys_markdown() {
  std::string s =
      "# Experiment file keys\n\n"
      "Generated by `curio-run --print-keys` from the field tables in "
      "`framework/src/engine/config/experiment_fields.cpp`; do not edit by hand.\n"
      "`*` stands for a dataset name. Unknown keys are errors.\n\n"
      "| key | type | default | meaning |\n| --- | --- | --- | --- |\n";
  for (const auto& k : experiment_keys())
    s += "| `" + k.path + "` | " + k.type + " | " + k.default_value + " | " + k.meaning +
         (k.affects_results ? "" : " (†)") + " |\n";
  s += "\nA slot is `{type: NAME}` or `{path: FILE.so}` with optional `params:` (and `label:` "
       "for policies); each plug-in declares and validates its own `params:` "
       "(`curio-run --list-plugins --verbose` shows them).\n"
       "\n(†): the key cannot change what a run computes, and is left out of the computation "
       "hash: a run that differs only there still resumes (`--resume`) and merges.\n"
       "\nThe sections `training:`, `pretrain:` and `train:` are still read, with a warning, "
       "as `vision_training:`, `vision_pretraining:` and `policy_training:`; `--set` takes "
       "either name.\n";
  return s;
}

const DatasetSpec& Experiment::dataset(const std::string& dataset_name) const {
  for (const auto& d : datasets)
    if (d.name == dataset_name) return d;
  throw ConfigError(file + ": no dataset named '" + dataset_name + "'");
}

Protocol read_protocol(const YAML::Node& protocol, const std::string& source) {
  YAML::Node doc(YAML::NodeType::Map);
  doc["protocol"] = protocol;
  const Section<Experiment>& document = experiment_document();
  Experiment e;
  e.file = source;
  for (const Field<Experiment>& f : document.fields)
    if (f.doc.key == "protocol") f.read(YamlMap(source, doc, "", {"protocol"}), e, e);
  return e.protocol;
}

nlohmann::ordered_json resolved_config(const Experiment& e) {
  return experiment_document().write(e);
}

DialogSettings Experiment::dialog_settings() const {
  DialogSettings d;
  d.rounds = protocol.rounds;
  d.dialog_end = protocol.dialog_end;
  d.threshold_floor = protocol.threshold_floor;
  d.composer.describe_asked_concept = protocol.describe_asked_concept;
  d.training = vision_training;
  return d;
}

std::string Experiment::section_key(const std::string& current) const {
  const auto it = old_section_names.find(current);
  return it == old_section_names.end() ? current : it->second;
}

Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml_file(path);
  Experiment e;
  e.file = path;
  e.base_dir = fs::path(path).parent_path().string();
  if (e.base_dir.empty()) e.base_dir = ".";
  if (!root.IsMap()) throw yaml_error(path, root, "expected a mapping at the top of the file");
  check_section_names(path, root);
  if (root["extends"].IsDefined()) root = apply_extends(e, root);
  for (const auto& o : overrides) apply_override(root, o);
  for (const auto& r : renamed_sections())
    if (section_spelling(root, r.name) == r.old_name) e.old_section_names[r.name] = r.old_name;
  e.resolved = with_current_names(root);
  const YamlMap doc(path, root, "", document_keys(root));
  experiment_document().read(doc, e, e);
  return e;
}

}  // namespace curio
