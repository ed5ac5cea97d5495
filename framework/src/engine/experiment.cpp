// SPDX-License-Identifier: MIT
// Experiment files: key table, extends, --set overrides, validation (curio/engine/experiment.hpp).
#include <curio/engine/experiment.hpp>

#include <algorithm>
#include <limits>
#include <filesystem>
#include <set>
#include <sstream>

#include <curio/core/yaml_reader.hpp>
#include <curio/engine/path_names.hpp>
#include <curio/engine/results.hpp>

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

// The single source of truth for the experiment schema: validation derives its known-key
// lists from here, and experiments/KEYS.md is generated from it.
const std::vector<ExperimentKey> kKeys = {
    {"schema_version", "integer", "(required)", "experiment file format; must be 1"},
    {"experiment", "string", "(required)", "name; results go to <output_dir>/<experiment>/"},
    {"extends", "path", "", "a base file whose top-level keys this file's keys replace (one level)"},
    {"seed", "integer", "0", "master seed; every fold, image and plug-in seed derives from it"},
    {"seeds", "list of integers", "", "run the whole protocol once per seed (replaces seed); the summary spans seeds x folds"},
    {"threads", "integer", "0", "worker threads for folds (0: one per core); results do not depend on it"},
    {"output_dir", "path", "results", "where results/<experiment>/ is written (relative to the working directory)"},
    {"datasets", "mapping", "(required)", "named datasets; each a path, or how to generate it"},
    {"datasets.*.path", "path", "(cache)", "a curio dataset directory (scenes.json + images/); relative to this file"},
    {"datasets.*.schema", "string", "(from scenes.json)", "attribute schema name or .yaml file"},
    {"datasets.*.generate", "mapping", "", "render the dataset when its path does not exist"},
    {"datasets.*.generate.split", "string", "(required)", "standard | novel | mixed (paper section 5.1)"},
    {"datasets.*.generate.subset", "string", "test", "train | val | test (900/300/600 images)"},
    {"datasets.*.generate.count", "integer", "(subset size)", "number of images"},
    {"datasets.*.generate.seed", "integer", "2018", "renderer seed"},
    {"datasets.*.generate.width", "integer", "480", "image width in pixels"},
    {"datasets.*.generate.height", "integer", "320", "image height in pixels"},
    {"evaluate", "list of strings", "(required)", "dataset names to evaluate every policy on"},
    {"protocol", "mapping", "", "evaluation protocol (paper section 5.2)"},
    {"protocol.folds", "integer", "12", "folds per test set; each fold is one episode with a fresh visual system"},
    {"protocol.images_per_fold", "integer", "50", "images per fold (episode length n)"},
    {"protocol.rounds", "integer", "50", "dialog budget T per image"},
    {"protocol.recall_at", "list of integers", "[10, 20, 50]", "rounds K reported as R@K"},
    {"protocol.dialog_end", "string", "all_known", "when a dialog ends before its budget: all_known (every memory entry one-hot), all_confirmed (every entry answered by the Oracle, so that beliefs from the visual system get checked) or budget (never)"},
    {"protocol.stop_when_all_known", "boolean", "true", "older spelling: true is dialog_end: all_known, false is dialog_end: budget"},
    {"protocol.threshold_floor", "number", "0.9", "f_v threshold tau_i = max(floor, exp(-i/n))"},
    {"protocol.recognition_every", "integer", "5", "measure the visual system on the other folds every k images"},
    {"protocol.fit_to_data", "boolean", "false", "a dataset with fewer than folds x images_per_fold images gets floor(size / folds) per fold instead of an error"},
    {"training", "mapping", "", "visual-system updates after each image (paper appendix)"},
    {"training.enabled", "boolean", "true", "false: the visual system never learns (Ours w/o V)"},
    {"training.steps", "integer", "50", "gradient steps per update"},
    {"training.learning_rate", "number", "1.0e-4", "Adam step size at the first image"},
    {"training.lr_decay", "number", "0.99", "learning-rate factor per image"},
    {"training.min_labels_per_state", "integer", "5", "a concept trains once it has this many x n_a labels"},
    {"pretrain", "mapping", "", "start every fold with a visual system trained on a dataset's true labels (Ours-Partial)"},
    {"pretrain.dataset", "string", "(required)", "dataset whose true labels (mapped by state name into the evaluated schema) it learns"},
    {"pretrain.steps", "integer", "300", "Adam steps of that one training (chosen on Mixed validation: sweeps/pretrain_steps_val.yaml)"},
    {"pretrain.learning_rate", "number", "3.0e-4", "Adam step size of that training (chosen on Mixed validation: sweeps/pretrain_lr_val.yaml)"},
    {"vision", "slot", "(required)", "visual-system plug-in: {type: NAME | path: FILE, params: {...}}"},
    {"oracle", "slot", "{type: clevr}", "Oracle plug-in"},
    {"policies", "list of slots", "(required)", "question policies, each {label, type | path, params}"},
    {"train", "mapping", "", "curio-train only: Algorithm 2 for one learning policy"},
    {"train.policy", "string", "(first policy)", "label of the policy slot to train"},
    {"train.dataset", "string", "(required)", "dataset the training episodes are sampled from"},
    {"train.episodes", "integer", "200", "training episodes"},
    {"train.images_per_episode", "integer", "100", "images per episode (n)"},
    {"train.batch_episodes", "integer", "1", "episodes per update: a synchronous A2C batch, run in parallel (threads, MPI ranks); the mean of their gradients is one step"},
    {"train.validation_dataset", "string", "", "dataset for validation (greedy policy); empty: none"},
    {"train.validate_every", "integer", "10", "validate every k episodes (and after the last)"},
    {"train.validation_folds", "integer", "2", "validation folds"},
    {"train.validation_images_per_fold", "integer", "50", "images per validation fold"},
    {"train.checkpoint", "path", "(required)", "where the best policy checkpoint is written; relative to this file"},
    {"sweep", "mapping", "", "the experiment (curio-run) or the training (curio-train) once per value of one key, to choose a default on validation data (evaluated and validation datasets must be generated train or val subsets)"},
    {"sweep.key", "string", "(required)", "the dotted key that changes, as --set names it (e.g. vision.params.batch_size)"},
    {"sweep.values", "list", "(required)", "its values, each run into <output_dir>/<experiment>/<key>_<value>/"},
    {"sweep.metric", "string", "R@<T>", "what sweep.md compares: R@K for a K of protocol.recall_at, or AUC (curio-train: R@T, the validation recall that picks checkpoints)"},
    {"outputs", "mapping", "", "what to write besides the CSVs and summary.json"},
    {"outputs.tables", "boolean", "true", "Markdown and LaTeX tables"},
    {"outputs.plots", "boolean", "true", "PNG and SVG plots"},
    {"outputs.reference", "path", "", "numbers to print beside the results in report.html (e.g. the paper's Table 1: experiments/paper_table1.yaml), relative to the experiment file"},
};

const std::vector<std::string> kSlotKeys = {"label", "type", "path", "params"};

std::vector<std::string> children(const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& k : kKeys) {
    const std::string p = k.path;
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
  for (const auto& k : kKeys)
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
std::string pattern_of(const std::vector<std::string>& parts) {
  std::string p;
  for (size_t i = 0; i < parts.size(); ++i) {
    std::string part = parts[i];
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
    if (parent.empty() || (section && std::string(section->type) == "mapping")) {
      const std::vector<std::string> known = children(parent);
      if (!known.empty() && std::find(known.begin(), known.end(), parts.back()) == known.end())
        throw ConfigError("--set " + option + ": unknown key '" + parts.back() + "'" +
                          (parent.empty() ? std::string()
                                          : " in '" + option.substr(0, option.rfind('.', option.find('='))) + "'") +
                          did_you_mean(parts.back(), known) + " (known keys: " +
                          join_keys(known) + ")");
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
                      (type == "integer" ? std::string("an integer")
                       : type == "number" ? std::string("a finite number")
                       : type == "boolean" ? std::string("true or false")
                                           : std::string("a string")) +
                      ", got " + yaml_describe(value));
  }
}

void apply_override(YAML::Node& root, const std::string& option) {
  const size_t eq = option.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + option + ": expected key=value (e.g. protocol.folds=2)");
  const std::string key = option.substr(0, eq);
  const std::string text = option.substr(eq + 1);
  const std::vector<std::string> parts = split_dots(key);
  YAML::Node value;
  // Lists and mappings are written in YAML flow style; a plain scalar stays a string node
  // without a file mark, so errors about it name the option instead of a line.
  if (!text.empty() && (text.front() == '[' || text.front() == '{'))
    value = load_yaml_string(text, "--set " + option);
  else
    value = YAML::Node(text);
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

PluginSlot read_slot(const std::string& file, const YAML::Node& node, const std::string& path,
                     const std::string& base_dir, bool with_label) {
  std::vector<std::string> known = kSlotKeys;
  if (!with_label) known.erase(known.begin());
  const YamlMap m(file, node, path, known);
  PluginSlot s;
  s.file = file;
  s.where = yaml_where(file, node);
  s.type = m.get_string("type", "");
  s.path = m.get_string("path", "");
  if (s.type.empty() == s.path.empty())
    throw yaml_error(file, node, "'" + path + "': give exactly one of 'type' (a plug-in name) or "
                                 "'path' (a .so file)");
  if (!s.path.empty() && fs::path(s.path).is_relative())
    s.path = (fs::path(base_dir) / s.path).lexically_normal().string();
  s.label = with_label ? m.get_string("label", s.type.empty() ? fs::path(s.path).stem().string()
                                                              : s.type)
                       : s.type;
  s.params = m.optional("params");
  if (s.params.IsDefined() && !s.params.IsMap())
    throw m.error("params", "expected a mapping, got " + yaml_describe(s.params));
  return s;
}

std::vector<int> read_int_list(const YamlMap& m, const std::string& key) {
  const YAML::Node n = m.required(key);
  if (!n.IsSequence()) throw m.error(key, "expected a list of integers, got " + yaml_describe(n));
  std::vector<int> out;
  for (size_t i = 0; i < n.size(); ++i)
    out.push_back(static_cast<int>(
        yaml_as_int(m.file(), n[i], m.key_path(key) + "[" + std::to_string(i) + "]")));
  return out;
}

void require_positive(const YamlMap& m, const std::string& key, long long v) {
  if (v <= 0) throw m.error(key, "must be positive, got " + std::to_string(v));
}

// An int-sized key: a value beyond int would wrap in the cast.
int get_int32(const YamlMap& m, const std::string& key, long long fallback);

// An integer key within [lo, hi], read before any narrowing cast can wrap it.
long long get_in_range(const YamlMap& m, const std::string& key, long long fallback, long long lo,
                       long long hi, const std::string& why = "") {
  const long long v = m.get_int(key, fallback);
  if (v < lo || v > hi)
    throw m.error(key, "expected " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                           std::to_string(v) + (why.empty() ? "" : " (" + why + ")"));
  return v;
}

// An Adam step size: above 1 the weights leave any useful range in one step (1e300 made
// every prediction NaN, and the visual system silently stopped learning).
void check_learning_rate(const YamlMap& m, double v) {
  if (!(v > 0 && v <= 1))
    throw m.error("learning_rate", "must lie in (0, 1], got " +
                                       yaml_as_string(m.file(), m.required("learning_rate"), "learning_rate"));
}

int get_int32(const YamlMap& m, const std::string& key, long long fallback) {
  return static_cast<int>(get_in_range(m, key, fallback, std::numeric_limits<int>::min(),
                                       std::numeric_limits<int>::max()));
}

}  // namespace

const std::vector<ExperimentKey>& experiment_keys() { return kKeys; }

std::string experiment_keys_markdown() {
  std::string s =
      "# Experiment file keys\n\n"
      "Generated by `curio-run --print-keys` from the key table in "
      "`framework/src/engine/experiment.cpp`; do not edit by hand.\n"
      "`*` stands for a dataset name. Unknown keys are errors.\n\n"
      "| key | type | default | meaning |\n| --- | --- | --- | --- |\n";
  for (const auto& k : kKeys)
    s += std::string("| `") + k.path + "` | " + k.type + " | " + k.default_value + " | " +
         k.meaning + " |\n";
  s += "\nA slot is `{type: NAME}` or `{path: FILE.so}` with optional `params:` (and `label:` "
       "for policies); each plug-in declares and validates its own `params:` "
       "(`curio-run --list-plugins --verbose` shows them).\n";
  return s;
}

const DatasetSpec& Experiment::dataset(const std::string& dataset_name) const {
  for (const auto& d : datasets)
    if (d.name == dataset_name) return d;
  throw ConfigError(file + ": no dataset named '" + dataset_name + "'");
}

std::map<std::string, ParamValue> validate_params(const std::vector<ParamSpec>& specs,
                                                  const YAML::Node& params,
                                                  const std::string& file,
                                                  const std::string& where_path,
                                                  const std::string& base_dir) {
  std::vector<std::string> known;
  bool open = false;
  for (const auto& s : specs) {
    if (s.name == kAnyOtherParam) open = true;
    else known.push_back(s.name);
  }
  std::map<std::string, ParamValue> out;
  YAML::Node node = params.IsDefined() && !params.IsNull() ? params : YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap())
    throw yaml_error(file, node, where_path + ": expected a mapping, got " + yaml_describe(node));
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    if (open && std::find(known.begin(), known.end(), key) == known.end()) {
      ParamValue v;
      v.type = ParamType::string;
      v.where = yaml_where(file, kv.second);
      if (kv.second.IsScalar()) {
        v.text = kv.second.Scalar();
      } else {
        YAML::Emitter flow;
        flow.SetMapFormat(YAML::Flow);
        flow.SetSeqFormat(YAML::Flow);
        flow << kv.second;
        v.text = flow.c_str();
      }
      out[key] = v;
      continue;
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw yaml_error(file, kv.first, "unknown key '" + key + "' in '" + where_path + "'" +
                                           did_you_mean(key, known) + " (known keys: " +
                                           (list.empty() ? "none" : list) + ")");
    }
  }
  for (const auto& spec : specs) {
    if (spec.name == kAnyOtherParam) continue;
    ParamValue v;
    v.type = spec.type;
    YAML::Node value = node[spec.name];
    if (value.IsDefined() && value.IsNull())
      throw yaml_error(file, value, where_path + "." + spec.name + ": expected a " +
                                        param_type_name(spec.type) + ", got nothing (leave the "
                                        "key out for its default, " +
                                        (spec.default_value.empty() ? "\"\"" : spec.default_value) + ")");
    if (!value.IsDefined()) {
      if (spec.required)
        throw yaml_error(file, node, "missing key '" + spec.name + "' in '" + where_path + "'");
      value = YAML::Node(spec.default_value);
      v.where = "default";
    } else {
      v.where = yaml_where(file, value);
    }
    const std::string what = where_path + "." + spec.name;
    switch (spec.type) {
      case ParamType::boolean: v.boolean = yaml_as_bool(file, value, what); break;
      case ParamType::integer:
        v.integer = yaml_as_int(file, value, what);
        v.number = static_cast<double>(v.integer);
        break;
      case ParamType::number: v.number = yaml_as_double(file, value, what); break;
      case ParamType::string: break;
      case ParamType::path: break;
    }
    v.text = yaml_as_string(file, value, what);
    if (spec.type == ParamType::path && !v.text.empty() && fs::path(v.text).is_relative() &&
        v.where != "default")
      v.text = (fs::path(base_dir) / v.text).lexically_normal().string();
    out[spec.name] = v;
  }
  return out;
}

Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml_file(path);
  Experiment e;
  e.file = path;
  e.base_dir = fs::path(path).parent_path().string();
  if (e.base_dir.empty()) e.base_dir = ".";
  if (!root.IsMap()) throw yaml_error(path, root, "expected a mapping at the top of the file");

  // extends: the base's top-level keys, each replaced whole by the child's.
  if (root["extends"].IsDefined()) {
    const std::string base_rel = yaml_as_string(path, root["extends"], "extends");
    const std::string base_path = (fs::path(e.base_dir) / base_rel).lexically_normal().string();
    if (!fs::exists(base_path))
      throw yaml_error(path, root["extends"], "extends: no such file '" + base_path + "'");
    YAML::Node base = load_yaml_file(base_path);
    e.extends_file = base_path;
    if (!base.IsMap()) throw yaml_error(base_path, base, "expected a mapping at the top");
    if (base["extends"].IsDefined())
      throw yaml_error(base_path, base["extends"],
                       "extends: a base file cannot extend another (one level only)");
    YAML::Node merged(YAML::NodeType::Map);
    for (const auto& kv : base) merged[kv.first.Scalar()] = kv.second;
    for (const auto& kv : root)
      if (kv.first.Scalar() != "extends") merged[kv.first.Scalar()] = kv.second;
    root = merged;
  }
  for (const auto& o : overrides) apply_override(root, o);
  e.resolved = root;

  const std::string& f = path;
  const YamlMap doc(f, root, "", children(""));
  const long long version = doc.get_int("schema_version");
  if (version != 1)
    throw doc.error("schema_version", "this curio reads schema_version 1, got " +
                                          std::to_string(version));
  e.name = doc.get_string("experiment");
  // The name is a folder below output_dir (curio/engine/path_names.hpp).
  if (const std::string why = path_component_problem(e.name); !why.empty())
    throw doc.error("experiment", "'" + e.name + "' " + why +
                                      "; it names the results folder <output_dir>/<experiment>, "
                                      "so it must be one plain folder name");
  e.seed = static_cast<uint64_t>(get_in_range(doc, "seed", 0, 0, std::numeric_limits<long long>::max()));
  if (doc.has("seeds")) {
    const YAML::Node list = doc.required("seeds");
    if (!list.IsSequence() || list.size() == 0)
      throw doc.error("seeds", "expected a non-empty list of integers");
    for (size_t i = 0; i < list.size(); ++i) {
      const long long v = yaml_as_int(f, list[i], "seeds[" + std::to_string(i) + "]");
      if (v < 0) throw doc.error("seeds", "seeds[" + std::to_string(i) + "] must be >= 0");
      if (std::find(e.seeds.begin(), e.seeds.end(), static_cast<uint64_t>(v)) != e.seeds.end())
        throw doc.error("seeds", "seed " + std::to_string(v) + " is listed twice");
      e.seeds.push_back(static_cast<uint64_t>(v));
    }
    e.seed = e.seeds.front();
  } else {
    e.seeds = {e.seed};
  }
  e.threads = get_int32(doc, "threads", 0);
  if (e.threads < 0) throw doc.error("threads", "must be 0 (one per core) or positive");
  e.output_dir = doc.get_string("output_dir", "results");
  // "" would silently mean the working directory.
  if (e.output_dir.empty())
    throw doc.error("output_dir", "is empty; name a folder (the default is 'results')");

  // datasets
  const YAML::Node ds = doc.required("datasets");
  if (!ds.IsMap() || ds.size() == 0)
    throw doc.error("datasets", "expected a mapping of dataset names, got " + yaml_describe(ds));
  for (const auto& kv : ds) {
    DatasetSpec d;
    d.name = kv.first.Scalar();
    if (const std::string why = path_component_problem(d.name); !why.empty())
      throw yaml_error(f, kv.first, "dataset name '" + d.name + "' " + why +
                                        "; it names a results folder, so it must be one "
                                        "plain folder name");
    const YamlMap m(f, kv.second, "datasets." + d.name, children("datasets.*"));
    d.where = yaml_where(f, kv.second);
    d.path = m.get_string("path", "");
    if (!d.path.empty() && fs::path(d.path).is_relative())
      d.path = (fs::path(e.base_dir) / d.path).lexically_normal().string();
    d.schema = m.get_string("schema", "");
    if (m.has("generate")) {
      const YamlMap g(f, m.required("generate"), m.key_path("generate"),
                      children("datasets.*.generate"));
      d.has_generate = true;
      d.generate.split = g.get_string("split");
      if (d.generate.split != "standard" && d.generate.split != "novel" &&
          d.generate.split != "mixed")
        throw g.error("split", "expected standard, novel or mixed, got '" + d.generate.split + "'");
      d.generate.subset = g.get_string("subset", "test");
      const int sizes[] = {900, 300, 600};
      const char* subsets[] = {"train", "val", "test"};
      int default_count = -1;
      for (int i = 0; i < 3; ++i)
        if (d.generate.subset == subsets[i]) default_count = sizes[i];
      if (default_count < 0)
        throw g.error("subset", "expected train, val or test, got '" + d.generate.subset + "'");
      d.generate.count = static_cast<int>(get_in_range(g, "count", default_count, 1, 1000000));
      d.generate.seed = static_cast<uint64_t>(
          get_in_range(g, "seed", 2018, 0, std::numeric_limits<long long>::max()));
      d.generate.width = static_cast<int>(get_in_range(g, "width", 480, 16, 8192, "pixels"));
      d.generate.height = static_cast<int>(get_in_range(g, "height", 320, 16, 8192, "pixels"));
    } else if (d.path.empty()) {
      throw yaml_error(f, kv.second, "'datasets." + d.name +
                                         "': give a 'path', or 'generate' to render it "
                                         "(e.g. --set datasets." + d.name + ".path=DIR)");
    }
    e.datasets.push_back(d);
  }
  e.evaluate = doc.get_string_list("evaluate");
  if (e.evaluate.empty()) throw doc.error("evaluate", "name at least one dataset");
  for (size_t i = 0; i < e.evaluate.size(); ++i) {
    bool found = false;
    std::string names;
    for (const auto& d : e.datasets) {
      found = found || d.name == e.evaluate[i];
      names += (names.empty() ? "" : ", ") + d.name;
    }
    if (!found)
      throw yaml_error(f, doc.required("evaluate")[i],
                       "evaluate: no dataset named '" + e.evaluate[i] + "'; declared: " + names);
    // A repeated entry would give two identical columns and twice the folds of one dataset.
    for (size_t j = 0; j < i; ++j)
      if (e.evaluate[j] == e.evaluate[i])
        throw yaml_error(f, doc.required("evaluate")[i],
                         "evaluate: '" + e.evaluate[i] + "' is listed twice");
  }

  if (doc.has("protocol")) {
    const YamlMap p(f, doc.required("protocol"), "protocol", children("protocol"));
    Protocol& pr = e.protocol;
    pr.folds = static_cast<int>(get_in_range(p, "folds", pr.folds, 1, 100000));
    pr.images_per_fold = get_int32(p, "images_per_fold", pr.images_per_fold);
    require_positive(p, "images_per_fold", pr.images_per_fold);
    // A fold keeps a record per image and round (about 200 bytes with its CSV row): 10^4
    // rounds x 50 images is 100 MB, 10^9 rounds would be 10 TB.
    pr.rounds = static_cast<int>(get_in_range(p, "rounds", pr.rounds, 1, 10000,
                                              "each round of each image is kept in memory"));
    if (p.has("recall_at")) pr.recall_at = read_int_list(p, "recall_at");
    for (size_t i = 0; i < pr.recall_at.size(); ++i) {
      const int k = pr.recall_at[i];
      if (k < 0 || k > pr.rounds)
        throw p.error("recall_at", "each K must lie in 0..rounds (" + std::to_string(pr.rounds) +
                                       "), got " + std::to_string(k));
      for (size_t j = 0; j < i; ++j)
        if (pr.recall_at[j] == k)
          throw p.error("recall_at", std::to_string(k) + " is listed twice (each K is one column)");
    }
    if (p.has("dialog_end")) {
      const std::string end = p.get_string("dialog_end", "");
      if (end == "all_known") {
        pr.dialog_end = DialogEnd::all_known;
      } else if (end == "all_confirmed") {
        pr.dialog_end = DialogEnd::all_confirmed;
      } else if (end == "budget") {
        pr.dialog_end = DialogEnd::budget;
      } else {
        throw p.error("dialog_end", "expected all_known, all_confirmed or budget, got '" + end + "'");
      }
    }
    if (p.has("stop_when_all_known")) {
      const DialogEnd old = p.get_bool("stop_when_all_known", true) ? DialogEnd::all_known
                                                                     : DialogEnd::budget;
      if (p.has("dialog_end") && old != pr.dialog_end)
        throw p.error("stop_when_all_known", std::string("contradicts dialog_end: ") +
                                                 dialog_end_name(pr.dialog_end) +
                                                 " (keep only dialog_end)");
      pr.dialog_end = old;
    }
    pr.threshold_floor = p.get_double("threshold_floor", pr.threshold_floor);
    // A probability threshold: outside [0, 1] every belief (or none) would pass.
    if (!(pr.threshold_floor >= 0 && pr.threshold_floor <= 1))
      throw p.error("threshold_floor", "must lie in [0, 1] (a probability), got " +
                                           yaml_as_string(f, p.required("threshold_floor"), "threshold_floor"));
    pr.recognition_every = get_int32(p, "recognition_every", pr.recognition_every);
    require_positive(p, "recognition_every", pr.recognition_every);
    pr.fit_to_data = p.get_bool("fit_to_data", pr.fit_to_data);
  }
  if (doc.has("training")) {
    const YamlMap t(f, doc.required("training"), "training", children("training"));
    VisionTraining& tr = e.training;
    tr.enabled = t.get_bool("enabled", tr.enabled);
    tr.steps = get_int32(t, "steps", tr.steps);
    require_positive(t, "steps", tr.steps);
    tr.learning_rate = t.get_double("learning_rate", tr.learning_rate);
    check_learning_rate(t, tr.learning_rate);
    tr.lr_decay = t.get_double("lr_decay", tr.lr_decay);
    if (!(tr.lr_decay > 0 && tr.lr_decay <= 1)) throw t.error("lr_decay", "must lie in (0, 1]");
    tr.min_labels_per_state =
        get_int32(t, "min_labels_per_state", tr.min_labels_per_state);
    if (tr.min_labels_per_state < 0) throw t.error("min_labels_per_state", "must be >= 0");
  }

  if (doc.has("pretrain")) {
    const YamlMap t(f, doc.required("pretrain"), "pretrain", children("pretrain"));
    VisionPretraining& pt = e.pretrain;
    pt.present = true;
    pt.dataset = t.get_string("dataset");
    bool known = false;
    for (const auto& d : e.datasets) known = known || d.name == pt.dataset;
    if (!known) throw t.error("dataset", "no dataset named '" + pt.dataset + "'");
    pt.steps = get_int32(t, "steps", pt.steps);
    require_positive(t, "steps", pt.steps);
    pt.learning_rate = t.get_double("learning_rate", pt.learning_rate);
    check_learning_rate(t, pt.learning_rate);
  }
  e.vision = read_slot(f, doc.required("vision"), "vision", e.base_dir, false);
  if (doc.has("oracle")) {
    e.oracle = read_slot(f, doc.required("oracle"), "oracle", e.base_dir, false);
  } else {
    e.oracle.type = e.oracle.label = "clevr";
    e.oracle.file = f;
  }
  const YAML::Node pol = doc.required("policies");
  if (!pol.IsSequence() || pol.size() == 0)
    throw doc.error("policies", "expected a non-empty list of policy slots, got " +
                                    yaml_describe(pol));
  std::set<std::string> labels;
  std::vector<NamedComponent> folders;
  for (size_t i = 0; i < pol.size(); ++i) {
    PluginSlot s = read_slot(f, pol[i], "policies[" + std::to_string(i) + "]", e.base_dir, true);
    if (!labels.insert(s.label).second)
      throw yaml_error(f, pol[i], "policies[" + std::to_string(i) + "]: duplicate label '" +
                                      s.label + "'");
    folders.push_back({s.label, label_directory(s.label), s.where});
    e.policies.push_back(s);
  }
  // Two labels that differ only in case or punctuation would write one folder, and the
  // second policy's folds would silently stand for both rows.
  if (const std::string clash = component_collision(folders, "policy labels"); !clash.empty())
    throw yaml_error(f, pol, "policies: " + clash);
  if (doc.has("train")) {
    const YamlMap t(f, doc.required("train"), "train", children("train"));
    TrainingSpec& tr = e.train;
    tr.present = true;
    tr.policy = t.get_string("policy", e.policies[0].label);
    bool known_policy = false;
    for (const auto& p : e.policies) known_policy = known_policy || p.label == tr.policy;
    if (!known_policy) throw t.error("policy", "no policy labelled '" + tr.policy + "'");
    auto dataset_name = [&](const std::string& key) {
      const std::string name = t.get_string(key);
      for (const auto& d : e.datasets)
        if (d.name == name) return name;
      throw t.error(key, "no dataset named '" + name + "'");
    };
    tr.dataset = dataset_name("dataset");
    tr.episodes = get_int32(t, "episodes", tr.episodes);
    require_positive(t, "episodes", tr.episodes);
    tr.images_per_episode = get_int32(t, "images_per_episode", tr.images_per_episode);
    require_positive(t, "images_per_episode", tr.images_per_episode);
    if (t.has("validation_dataset")) {
      tr.validation_dataset = dataset_name("validation_dataset");
      // Validation picks the checkpoint: a test split there would make the test a tuning set.
      const DatasetSpec& v = e.dataset(tr.validation_dataset);
      if (v.has_generate && v.generate.subset == "test")
        throw t.error("validation_dataset",
                      "'" + v.name + "' is the test subset of " + v.generate.split +
                          "; the checkpoint is chosen on it, so validate on a val subset "
                          "(generate: {split: " + v.generate.split + ", subset: val})");
    }
    tr.batch_episodes = get_int32(t, "batch_episodes", tr.batch_episodes);
    require_positive(t, "batch_episodes", tr.batch_episodes);
    tr.validate_every = get_int32(t, "validate_every", tr.validate_every);
    require_positive(t, "validate_every", tr.validate_every);
    // The policy changes only between batches: validating inside one would be ambiguous.
    if (tr.validate_every % tr.batch_episodes != 0)
      throw t.error("validate_every", "must be a multiple of train.batch_episodes (" +
                                          std::to_string(tr.batch_episodes) + ")");
    tr.validation_folds = get_int32(t, "validation_folds", tr.validation_folds);
    require_positive(t, "validation_folds", tr.validation_folds);
    tr.validation_images_per_fold =
        get_int32(t, "validation_images_per_fold", tr.validation_images_per_fold);
    require_positive(t, "validation_images_per_fold", tr.validation_images_per_fold);
    tr.checkpoint = t.get_string("checkpoint");
    if (fs::path(tr.checkpoint).is_relative())
      tr.checkpoint = (fs::path(e.base_dir) / tr.checkpoint).lexically_normal().string();
  }
  if (doc.has("sweep")) {
    const YamlMap sw(f, doc.required("sweep"), "sweep", children("sweep"));
    SweepSpec& sp = e.sweep;
    sp.present = true;
    sp.key = sw.get_string("key");
    for (const char* own : {"sweep", "experiment", "output_dir", "extends", "schema_version"})
      if (sp.key == own || sp.key.rfind(std::string(own) + ".", 0) == 0)
        throw sw.error("key", "'" + sp.key + "' is set by the sweep itself; sweep another key");
    sp.values = sw.get_string_list("values");
    if (sp.values.empty()) throw sw.error("values", "expected at least one value");
    for (size_t i = 0; i < sp.values.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (sp.values[i] == sp.values[j])
          throw sw.error("values", "'" + sp.values[i] + "' is listed twice");
    sp.metric = sw.get_string("metric", "R@" + std::to_string(e.protocol.rounds));
    bool known_metric = sp.metric == "AUC";
    for (int k : e.protocol.recall_at) known_metric = known_metric || sp.metric == "R@" + std::to_string(k);
    known_metric = known_metric || sp.metric == "R@" + std::to_string(e.protocol.rounds);
    if (!known_metric)
      throw sw.error("metric", "expected AUC or R@K for a K of protocol.recall_at, got '" + sp.metric + "'");
    // A default is chosen on validation data, never on a test split: only generated train
    // and val subsets can be shown to be that.
    std::vector<std::string> judged = e.evaluate;
    if (e.train.present && !e.train.validation_dataset.empty())
      judged.push_back(e.train.validation_dataset);
    for (const std::string& name : judged) {
      const DatasetSpec& d = e.dataset(name);
      if (!d.has_generate || (d.generate.subset != "val" && d.generate.subset != "train"))
        throw sw.error("key", "a sweep chooses on validation data, but evaluated dataset '" + name +
                                  "' is " + (d.has_generate ? "the " + d.generate.subset + " subset"
                                                            : "read from a path, not generated") +
                                  "; evaluate generated val (or train) subsets");
    }
  }
  if (doc.has("outputs")) {
    const YamlMap o(f, doc.required("outputs"), "outputs", children("outputs"));
    e.write_tables = o.get_bool("tables", true);
    e.write_plots = o.get_bool("plots", true);
    if (o.has("reference")) {
      e.reference = o.get_string("reference");
      if (fs::path(e.reference).is_relative())
        e.reference = (fs::path(e.base_dir) / e.reference).lexically_normal().string();
      if (!fs::is_regular_file(e.reference))
        throw o.error("reference", "no such file '" + e.reference + "'");
    }
  }
  return e;
}

}  // namespace curio
