// SPDX-License-Identifier: MIT
// Field-table helpers: defaults as text, the shared checks, paths and renamed sections
// (curio/engine/config/config_fields.hpp).
#include <curio/engine/config/config_fields.hpp>

#include <cstdio>
#include <filesystem>

#include <curio/engine/config/experiment.hpp>
#include <curio/io/number_text.hpp>

namespace curio {
namespace fs = std::filesystem;

std::string default_text(long long v) { return std::to_string(v); }

std::string default_text(double v) { return format_general(v); }

std::string default_text(bool v) { return v ? "true" : "false"; }

std::string default_text(const std::string& v) { return v; }

std::string default_text(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

long long read_int_in_range(const YamlMap& m, const std::string& key, long long fallback,
                            const IntRange& range) {
  const long long v = m.get_int(key, fallback);
  if (v < range.lo || v > range.hi)
    throw m.error(key, "expected " + std::to_string(range.lo) + ".." + std::to_string(range.hi) +
                           ", got " + std::to_string(v) +
                           (range.why.empty() ? "" : " (" + range.why + ")"));
  return v;
}

void must_be_positive(const YamlMap& m, const std::string& key, long long v) {
  if (v <= 0) throw m.error(key, "must be positive, got " + std::to_string(v));
}

void must_be_non_negative(const YamlMap& m, const std::string& key, long long v) {
  if (v < 0) throw m.error(key, "must be >= 0");
}

void must_be_learning_rate(const YamlMap& m, const std::string& key, double v) {
  if (!(v > 0 && v <= 1))
    throw m.error(key, "must lie in (0, 1], got " + yaml_as_string(m.file(), m.required(key), key));
}

std::string resolve_experiment_path(const std::string& base_dir, const std::string& written) {
  if (written.empty() || fs::path(written).is_absolute()) return written;
  return (fs::path(base_dir) / written).lexically_normal().string();
}

nlohmann::ordered_json yaml_as_json(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return nullptr;
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& x : n) a.push_back(yaml_as_json(x));
    return a;
  }
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (const auto& kv : n) o[kv.first.Scalar()] = yaml_as_json(kv.second);
  return o;
}

const std::vector<RenamedSection>& renamed_sections() {
  static const std::vector<RenamedSection> renamed = {
      {"vision_training", "training"},
      {"vision_pretraining", "pretrain"},
      {"policy_training", "train"},
  };
  return renamed;
}

std::string previous_section_name(const std::string& name) {
  for (const auto& r : renamed_sections())
    if (name == r.name) return r.old_name;
  return "";
}

std::string current_section_name(const std::string& key) {
  for (const auto& r : renamed_sections())
    if (key == r.old_name) return r.name;
  return key;
}

std::string hashed_section_name(const std::string& key) {
  const std::string previous = previous_section_name(key);
  return previous.empty() ? key : previous;
}

}  // namespace curio
