// SPDX-License-Identifier: MIT
// Run identities for manifests (curio/engine/results/manifest.hpp).
#include <curio/engine/results/manifest.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>

#include <curio/engine/config/config_fields.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/version.hpp>

namespace curio {
namespace fs = std::filesystem;

YAML::Node config_yaml(const nlohmann::ordered_json& config) {
  if (config.is_string()) return YAML::Node(config.get<std::string>());
  // A number or boolean as JSON spells it, which YAML reads back as the same value (and no
  // locale can change).
  if (config.is_number() || config.is_boolean()) return YAML::Node(config.dump());
  if (config.is_array()) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& x : config) seq.push_back(config_yaml(x));
    return seq;
  }
  if (config.is_object()) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [k, v] : config.items()) map[k] = config_yaml(v);
    return map;
  }
  return YAML::Node(YAML::NodeType::Null);
}

// The renamed sections under the names they had when hashes were first recorded, so that
// a file with the old names and the same file with the new ones hash alike (and resume and
// merge with results computed before the rename).
static nlohmann::ordered_json with_hashed_names(const nlohmann::ordered_json& c) {
  if (!c.is_object()) return c;
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& [k, v] : c.items()) out[hashed_section_name(k)] = v;
  return out;
}

// Removes the value at a dotted key of the experiment tables from `c` (whose sections carry
// their hashed names), when it is there.
static void erase_key(nlohmann::ordered_json& c, const std::string& dotted) {
  nlohmann::ordered_json* at = &c;
  size_t start = 0;
  for (bool first = true;; first = false) {
    const size_t dot = dotted.find('.', start);
    std::string part = dotted.substr(start, dot == std::string::npos ? dot : dot - start);
    if (first) part = hashed_section_name(part);
    if (!at->is_object() || !at->contains(part)) return;
    if (dot == std::string::npos) {
      at->erase(part);
      return;
    }
    at = &(*at)[part];
    start = dot + 1;
  }
}

std::string computation_hash(const Experiment& e) {
  // Taken of the text as written, not of resolved_config, so that a file hashes as it did
  // before the manifest was typed (and results made then still resume and merge).
  nlohmann::ordered_json c = with_hashed_names(yaml_as_json(e.resolved));
  // What cannot change the computation is a flag on its field (FieldDoc::affects_results).
  for (const ExperimentKey& k : experiment_keys())
    if (!k.affects_results && k.path.find('*') == std::string::npos) erase_key(c, k.path);
  return fnv1a_hex(c.dump());
}

// A resolved plug-in param as its declared type holds it.
static nlohmann::ordered_json param_json(const ParamValue& v) {
  switch (v.type) {
    case ParamType::boolean: return v.boolean;
    case ParamType::integer: return v.integer;
    case ParamType::number: return v.number;
    default: return v.text;
  }
}

std::string code_identity(const std::vector<const BoundPlugin*>& plugins) {
  std::string id = std::string("curio ") + CURIO_VERSION_STRING;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) id += "; exe " + sha256_file(exe.string());
  for (const BoundPlugin* p : plugins)
    id += "; " + p->plugin().name + " " + p->plugin().version + " " + sha256_file(p->plugin().path);
  return fnv1a_hex(id);
}

nlohmann::ordered_json plugin_identity(const BoundPlugin& b, const std::string& label) {
  nlohmann::ordered_json j;
  j["label"] = label;
  j["name"] = b.plugin().name;
  j["kind"] = plugin_kind_name(b.plugin().kind);
  j["version"] = b.plugin().version;
  j["abi"] = b.plugin().abi_version;
  j["file"] = b.plugin().path;
  j["sha256"] = sha256_file(b.plugin().path);
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [k, v] : b.config(0).values) params[k] = param_json(v);
  j["params"] = params;
  return j;
}

nlohmann::ordered_json dataset_identity(const Dataset& d, int images_per_fold) {
  nlohmann::ordered_json j;
  j["name"] = d.name;
  j["directory"] = fs::absolute(d.directory).lexically_normal().string();
  j["schema"] = d.schema->name;
  j["images"] = d.size();
  j["images_per_fold"] = images_per_fold;
  j["scenes_fnv1a"] = d.content_hash;
  return j;
}

namespace {

// The first line a shell command prints, and whether it exited 0.
bool run_line(const std::string& command, std::string* line) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return false;
  char buf[512];
  std::string out;
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  const int status = ::pclose(pipe);
  *line = out.substr(0, out.find('\n'));
  return status == 0;
}

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

SourceState source_state() {
  SourceState st;
  const char* env = std::getenv("CURIO_SOURCE_TREE");
  st.tree = env ? env : CURIO_SOURCE_DIR;
  if (st.tree.empty()) return st;
  const std::string git = "git -C " + shell_quoted(st.tree) + " ";
  std::string commit, changes;
  if (!run_line(git + "rev-parse HEAD 2>/dev/null", &commit) || commit.size() != 40) return st;
  // Tracked files only: results and caches beside the sources do not make a tree dirty.
  if (!run_line(git + "status --porcelain --untracked-files=no 2>/dev/null", &changes)) return st;
  st.commit = commit;
  st.clean = changes.empty();
  st.known = true;
  return st;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

}  // namespace curio
