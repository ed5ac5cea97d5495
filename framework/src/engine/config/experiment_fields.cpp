// SPDX-License-Identifier: MIT
// The field tables of experiment files, one per YAML section (experiment_fields.hpp): each
// key with its member, default, doc and check. experiments/KEYS.md is printed from them.
#include "experiment_fields.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <system_error>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/config/path_names.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

constexpr long long kMaxSeed = std::numeric_limits<long long>::max();

// A string key naming a declared dataset (error at the key otherwise).
std::string dataset_named(const YamlMap& m, const std::string& key, const Experiment& e) {
  const std::string name = m.get_string(key);
  for (const auto& d : e.datasets)
    if (d.name == name) return name;
  throw m.error(key, "no dataset named '" + name + "'");
}

// A path key's writer: absolute, so that a recorded configuration names the same files
// wherever it is read from (the files were resolved against the experiment file's folder).
template <class T>
typename Field<T>::Writer write_path(const char* key, std::string T::*member) {
  return [key = std::string(key), member](const T& t, nlohmann::ordered_json& out) {
    if (!(t.*member).empty()) out[key] = fs::absolute(t.*member).lexically_normal().string();
  };
}

// ---- datasets.* -----------------------------------------------------------------------

void read_generate_split(const YamlMap& g, GenerateSpec& s, const Experiment&) {
  s.split = g.get_string("split");
  if (s.split != "standard" && s.split != "novel" && s.split != "mixed")
    throw g.error("split", "expected standard, novel or mixed, got '" + s.split + "'");
}

// The subset fixes the default count (the paper's 900 / 300 / 600 images).
int subset_size(const std::string& subset) {
  if (subset == "train") return 900;
  if (subset == "val") return 300;
  if (subset == "test") return 600;
  return -1;
}

void read_generate_subset(const YamlMap& g, GenerateSpec& s, const Experiment&) {
  s.subset = g.get_string("subset", s.subset);
  if (subset_size(s.subset) < 0)
    throw g.error("subset", "expected train, val or test, got '" + s.subset + "'");
}

void read_generate_count(const YamlMap& g, GenerateSpec& s, const Experiment&) {
  s.count = static_cast<int>(read_int_in_range(g, "count", subset_size(s.subset), {1, 1000000}));
}

const Section<GenerateSpec>& generate_section() {
  static const Section<GenerateSpec> section{{
      custom_field<GenerateSpec>("split", "string", "(required)",
                                 "standard | novel | mixed (paper section 5.1)",
                                 read_generate_split, write_member("split", &GenerateSpec::split)),
      custom_field<GenerateSpec>("subset", "string", GenerateSpec{}.subset,
                                 "train | val | test (900/300/600 images)", read_generate_subset,
                                 write_member("subset", &GenerateSpec::subset)),
      custom_field<GenerateSpec>("count", "integer", "(subset size)", "number of images",
                                 read_generate_count, write_member("count", &GenerateSpec::count)),
      int_field("seed", &GenerateSpec::seed, "renderer seed", {}, {0, kMaxSeed}),
      int_field("width", &GenerateSpec::width, "image width in pixels", {}, {16, 8192, "pixels"}),
      int_field("height", &GenerateSpec::height, "image height in pixels", {},
                {16, 8192, "pixels"}),
  }};
  return section;
}

void read_dataset_path(const YamlMap& m, DatasetSpec& d, const Experiment& e) {
  d.path = resolve_experiment_path(e.base_dir, m.get_string("path", ""));
}

void read_dataset_generate(const YamlMap& m, DatasetSpec& d, const Experiment& e) {
  if (!m.has("generate")) return;
  const YamlMap g(m.file(), m.required("generate"), m.key_path("generate"),
                  generate_section().keys());
  d.has_generate = true;
  generate_section().read(g, d.generate, e);
}

void check_dataset_source(const YamlMap& m, DatasetSpec& d, const Experiment&) {
  if (!d.has_generate && d.path.empty())
    throw yaml_error(m.file(), m.node(),
                     "'datasets." + d.name +
                         "': give a 'path', or 'generate' to render it "
                         "(e.g. --set datasets." +
                         d.name + ".path=DIR)");
}

const Section<DatasetSpec>& dataset_section() {
  static const Section<DatasetSpec> section = [] {
    Section<DatasetSpec> s{{
        custom_field<DatasetSpec>(
            "path", "path", "(cache)",
            "a curio dataset directory (scenes.json + images/); relative to this file",
            read_dataset_path, write_path("path", &DatasetSpec::path)),
        custom_field<DatasetSpec>(
            "schema", "string", "(from scenes.json)", "attribute schema name or .yaml file",
            [](const YamlMap& m, DatasetSpec& d, const Experiment&) {
              d.schema = m.get_string("schema", "");
            },
            write_unless_empty("schema", &DatasetSpec::schema)),
        custom_field<DatasetSpec>("generate", "mapping", "",
                                  "render the dataset when its path does not exist",
                                  read_dataset_generate,
                                  [](const DatasetSpec& d, nlohmann::ordered_json& out) {
                                    if (d.has_generate)
                                      out["generate"] = generate_section().write(d.generate);
                                  }),
    }};
    s.fields.back().children = generate_section().docs();
    s.check = check_dataset_source;
    return s;
  }();
  return section;
}

void read_datasets(const YamlMap& doc, Experiment& e, const Experiment&) {
  const YAML::Node ds = doc.required("datasets");
  if (!ds.IsMap() || ds.size() == 0)
    throw doc.error("datasets", "expected a mapping of dataset names, got " + yaml_describe(ds));
  for (const auto& kv : ds) {
    DatasetSpec d;
    d.name = kv.first.Scalar();
    if (const std::string why = path_component_problem(d.name); !why.empty())
      throw yaml_error(doc.file(), kv.first,
                       "dataset name '" + d.name + "' " + why +
                           "; it names a results folder, so it must be one "
                           "plain folder name");
    const YamlMap m(doc.file(), kv.second, "datasets." + d.name, dataset_section().keys());
    d.where = yaml_where(doc.file(), kv.second);
    dataset_section().read(m, d, e);
    e.datasets.push_back(d);
  }
}

void write_datasets(const Experiment& e, nlohmann::ordered_json& out) {
  nlohmann::ordered_json& all = out["datasets"] = nlohmann::ordered_json::object();
  for (const DatasetSpec& d : e.datasets) all[d.name] = dataset_section().write(d);
}

void read_evaluate(const YamlMap& doc, Experiment& e, const Experiment&) {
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
      throw yaml_error(doc.file(), doc.required("evaluate")[i],
                       "evaluate: no dataset named '" + e.evaluate[i] + "'; declared: " + names);
    // A repeated entry would give two identical columns and twice the folds of one dataset.
    for (size_t j = 0; j < i; ++j)
      if (e.evaluate[j] == e.evaluate[i])
        throw yaml_error(doc.file(), doc.required("evaluate")[i],
                         "evaluate: '" + e.evaluate[i] + "' is listed twice");
  }
}

// ---- protocol -------------------------------------------------------------------------

void read_recall_at(const YamlMap& p, Protocol& pr, const Experiment&) {
  if (p.has("recall_at")) {
    const YAML::Node n = p.required("recall_at");
    if (!n.IsSequence())
      throw p.error("recall_at", "expected a list of integers, got " + yaml_describe(n));
    pr.recall_at.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string at = p.key_path("recall_at") + "[" + std::to_string(i) + "]";
      const long long k = yaml_as_int(p.file(), n[i], at);
      // Checked before it becomes an int: 4294967301 would otherwise run as 5.
      if (k < 0 || k > pr.rounds)
        throw p.error("recall_at", "each K must lie in 0..rounds (" + std::to_string(pr.rounds) +
                                       "), got " + std::to_string(k));
      pr.recall_at.push_back(static_cast<int>(k));
    }
  }
  for (size_t i = 0; i < pr.recall_at.size(); ++i) {
    const int k = pr.recall_at[i];
    if (k < 0 || k > pr.rounds)
      throw p.error("recall_at", "each K must lie in 0..rounds (" + std::to_string(pr.rounds) +
                                     "), got " + std::to_string(k));
    for (size_t j = 0; j < i; ++j)
      if (pr.recall_at[j] == k)
        throw p.error("recall_at", std::to_string(k) + " is listed twice (each K is one column)");
  }
}

void read_dialog_end(const YamlMap& p, Protocol& pr, const Experiment&) {
  if (!p.has("dialog_end")) return;
  const std::string end = p.get_string("dialog_end", "");
  for (DialogEnd d : {DialogEnd::all_known, DialogEnd::all_confirmed, DialogEnd::budget})
    if (end == dialog_end_name(d)) {
      pr.dialog_end = d;
      return;
    }
  throw p.error("dialog_end", "expected all_known, all_confirmed or budget, got '" + end + "'");
}

void read_stop_when_all_known(const YamlMap& p, Protocol& pr, const Experiment&) {
  if (!p.has("stop_when_all_known")) return;
  const DialogEnd old =
      p.get_bool("stop_when_all_known", true) ? DialogEnd::all_known : DialogEnd::budget;
  if (p.has("dialog_end") && old != pr.dialog_end)
    throw p.error("stop_when_all_known", std::string("contradicts dialog_end: ") +
                                             dialog_end_name(pr.dialog_end) +
                                             " (keep only dialog_end)");
  pr.dialog_end = old;
}

// A probability threshold: outside [0, 1] every belief (or none) would pass.
void must_be_probability(const YamlMap& p, const std::string& key, double v) {
  if (!(v >= 0 && v <= 1))
    throw p.error(key, "must lie in [0, 1] (a probability), got " +
                           yaml_as_string(p.file(), p.required(key), key));
}

const Section<Protocol>& protocol_section() {
  static const Section<Protocol> section{{
      int_field("folds", &Protocol::folds,
                "folds per test set; each fold is one episode with a fresh visual system", {},
                {1, 100000}),
      int_field("images_per_fold", &Protocol::images_per_fold, "images per fold (episode length n)",
                must_be_positive),
      // A fold keeps a record per image and round (about 200 bytes with its CSV row): 10^4
      // rounds x 50 images is 100 MB, 10^9 rounds would be 10 TB.
      int_field("rounds", &Protocol::rounds, "dialog budget T per image", {},
                {1, 10000, "each round of each image is kept in memory"}),
      custom_field<Protocol>("recall_at", "list of integers", default_text(Protocol{}.recall_at),
                             "rounds K reported as R@K", read_recall_at,
                             write_member("recall_at", &Protocol::recall_at)),
      custom_field<Protocol>(
          "dialog_end", "string", dialog_end_name(Protocol{}.dialog_end),
          "when a dialog ends before its budget: all_known (every memory entry one-hot), "
          "all_confirmed (every entry answered by the Oracle, so that beliefs from the visual "
          "system get checked) or budget (never)",
          read_dialog_end,
          [](const Protocol& pr, nlohmann::ordered_json& out) {
            out["dialog_end"] = dialog_end_name(pr.dialog_end);
          }),
      custom_field<Protocol>(
          "stop_when_all_known", "boolean", "true",
          "older spelling: true is dialog_end: all_known, false is dialog_end: budget",
          read_stop_when_all_known, writes_nothing<Protocol>()),
      number_field("threshold_floor", &Protocol::threshold_floor,
                   "f_v threshold tau_i = max(floor, exp(-i/n))", must_be_probability),
      bool_field("describe_asked_concept", &Protocol::describe_asked_concept,
                 "the target's description also names the asked concept's state where the "
                 "memory holds it (the appendix's template fills all four slots); false leaves "
                 "the asked concept out"),
      int_field("recognition_every", &Protocol::recognition_every,
                "measure the visual system on the other folds every k images", must_be_positive),
      bool_field("fit_to_data", &Protocol::fit_to_data,
                 "a dataset with fewer than folds x images_per_fold images gets floor(size / "
                 "folds) per fold instead of an error"),
  }};
  return section;
}

// ---- vision_training, vision_pretraining ------------------------------------------------

void must_be_decay(const YamlMap& t, const std::string& key, double v) {
  if (!(v > 0 && v <= 1)) throw t.error(key, "must lie in (0, 1]");
}

const Section<VisionTraining>& vision_training_section() {
  static const Section<VisionTraining> section{{
      bool_field("enabled", &VisionTraining::enabled,
                 "false: the visual system never learns (Ours w/o V)"),
      int_field("steps", &VisionTraining::steps, "gradient steps per update", must_be_positive),
      number_field("learning_rate", &VisionTraining::learning_rate,
                   "Adam step size at the first image", must_be_learning_rate),
      number_field("lr_decay", &VisionTraining::lr_decay, "learning-rate factor per image",
                   must_be_decay),
      int_field("min_labels_per_state", &VisionTraining::min_labels_per_state,
                "a concept trains once it has this many x n_a labels", must_be_non_negative),
  }};
  return section;
}

const Section<VisionPretraining>& vision_pretraining_section() {
  static const Section<VisionPretraining> section{
      {
          custom_field<VisionPretraining>(
              "dataset", "string", "(required)",
              "dataset whose true labels (mapped by state name into the evaluated schema) it "
              "learns",
              [](const YamlMap& m, VisionPretraining& p, const Experiment& e) {
                p.dataset = dataset_named(m, "dataset", e);
              },
              write_member("dataset", &VisionPretraining::dataset)),
          int_field("steps", &VisionPretraining::steps,
                    "Adam steps of that one training (chosen on Mixed validation: "
                    "sweeps/pretrain_steps_val.yaml)",
                    must_be_positive),
          number_field("learning_rate", &VisionPretraining::learning_rate,
                       "Adam step size of that training (chosen on Mixed validation: "
                       "sweeps/pretrain_lr_val.yaml)",
                       must_be_learning_rate),
      },
      &VisionPretraining::present};
  return section;
}

// ---- vision, oracle, policies ---------------------------------------------------------

PluginSlot read_slot(const std::string& file, const YAML::Node& node, const std::string& path,
                     const std::string& base_dir, bool with_label) {
  std::vector<std::string> known = {"label", "type", "path", "params"};
  if (!with_label) known.erase(known.begin());
  const YamlMap m(file, node, path, known);
  PluginSlot s;
  s.file = file;
  s.where = yaml_where(file, node);
  s.type = m.get_string("type", "");
  s.path = m.get_string("path", "");
  if (s.type.empty() == s.path.empty())
    throw yaml_error(file, node,
                     "'" + path +
                         "': give exactly one of 'type' (a plug-in name) or "
                         "'path' (a .so file)");
  s.path = resolve_experiment_path(base_dir, s.path);
  s.label = with_label
                ? m.get_string("label", s.type.empty() ? fs::path(s.path).stem().string() : s.type)
                : s.type;
  // A label is a row of every table and a folder name: one printable line.
  for (const char c : s.label)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      throw m.error(with_label ? "label" : "type",
                    "holds a control character (a line break, tab or the like); a label must be "
                    "one printable line");
  s.params = m.optional("params");
  if (s.params.IsDefined() && !s.params.IsMap())
    throw m.error("params", "expected a mapping, got " + yaml_describe(s.params));
  return s;
}

// A slot as read_slot reads it: its params as written, each scalar its text (their types
// are the plug-in's; the manifest's "plugins" records them resolved and typed).
nlohmann::ordered_json slot_json(const PluginSlot& s, bool with_label) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  if (with_label) j["label"] = s.label;
  if (!s.type.empty()) j["type"] = s.type;
  if (!s.path.empty()) j["path"] = fs::absolute(s.path).lexically_normal().string();
  if (s.params.IsDefined() && !s.params.IsNull()) j["params"] = yaml_as_json(s.params);
  return j;
}

void read_vision(const YamlMap& doc, Experiment& e, const Experiment&) {
  e.vision = read_slot(doc.file(), doc.required("vision"), "vision", e.base_dir, false);
}

void read_oracle(const YamlMap& doc, Experiment& e, const Experiment&) {
  if (doc.has("oracle")) {
    e.oracle = read_slot(doc.file(), doc.required("oracle"), "oracle", e.base_dir, false);
  } else {
    e.oracle.type = e.oracle.label = "clevr";
    e.oracle.file = doc.file();
  }
}

void read_policies(const YamlMap& doc, Experiment& e, const Experiment&) {
  const std::string& f = doc.file();
  const YAML::Node pol = doc.required("policies");
  if (!pol.IsSequence() || pol.size() == 0)
    throw doc.error("policies",
                    "expected a non-empty list of policy slots, got " + yaml_describe(pol));
  std::set<std::string> labels;
  std::vector<NamedComponent> folders;
  for (size_t i = 0; i < pol.size(); ++i) {
    const std::string where = "policies[" + std::to_string(i) + "]";
    PluginSlot s = read_slot(f, pol[i], where, e.base_dir, true);
    if (!labels.insert(s.label).second)
      throw yaml_error(f, pol[i], where + ": duplicate label '" + s.label + "'");
    folders.push_back({s.label, label_directory(s.label), s.where});
    e.policies.push_back(s);
  }
  // Two labels that differ only in case or punctuation would write one folder, and the
  // second policy's folds would silently stand for both rows.
  if (const std::string clash = component_collision(folders, "policy labels"); !clash.empty())
    throw yaml_error(f, pol, "policies: " + clash);
}

void write_policies(const Experiment& e, nlohmann::ordered_json& out) {
  nlohmann::ordered_json& all = out["policies"] = nlohmann::ordered_json::array();
  for (const PluginSlot& s : e.policies) all.push_back(slot_json(s, true));
}

// ---- policy_training ------------------------------------------------------------------

void read_trained_policy(const YamlMap& t, TrainingSpec& tr, const Experiment& e) {
  tr.policy = t.get_string("policy", e.policies[0].label);
  for (const auto& p : e.policies)
    if (p.label == tr.policy) return;
  throw t.error("policy", "no policy labelled '" + tr.policy + "'");
}

void read_validation_dataset(const YamlMap& t, TrainingSpec& tr, const Experiment& e) {
  if (!t.has("validation_dataset")) return;
  tr.validation_dataset = dataset_named(t, "validation_dataset", e);
  // Validation picks the checkpoint: a test split there would make the test a tuning set.
  const DatasetSpec& v = e.dataset(tr.validation_dataset);
  if (v.has_generate && v.generate.subset == "test")
    throw t.error("validation_dataset",
                  "'" + v.name + "' is the test subset of " + v.generate.split +
                      "; the checkpoint is chosen on it, so validate on a val subset "
                      "(generate: {split: " +
                      v.generate.split + ", subset: val})");
}

// The policy changes only between batches: validating inside one would be ambiguous.
void check_validate_every(const YamlMap& t, TrainingSpec& tr, const Experiment&) {
  if (tr.validate_every % tr.batch_episodes != 0)
    throw t.error("validate_every", "must be a multiple of " + t.key_path("batch_episodes") + " (" +
                                        std::to_string(tr.batch_episodes) + ")");
}

const Section<TrainingSpec>& policy_training_section() {
  static const Section<TrainingSpec> section{
      {
          custom_field<TrainingSpec>("policy", "string", "(first policy)",
                                     "label of the policy slot to train", read_trained_policy,
                                     write_member("policy", &TrainingSpec::policy)),
          custom_field<TrainingSpec>(
              "dataset", "string", "(required)", "dataset the training episodes are sampled from",
              [](const YamlMap& t, TrainingSpec& tr, const Experiment& e) {
                tr.dataset = dataset_named(t, "dataset", e);
              },
              write_member("dataset", &TrainingSpec::dataset)),
          int_field("episodes", &TrainingSpec::episodes, "training episodes", must_be_positive),
          int_field("images_per_episode", &TrainingSpec::images_per_episode,
                    "images per episode (n)", must_be_positive),
          int_field("batch_episodes", &TrainingSpec::batch_episodes,
                    "episodes per update: a synchronous A2C batch, run in parallel (threads, MPI "
                    "ranks); the mean of their gradients is one step",
                    must_be_positive),
          custom_field<TrainingSpec>(
              "validation_dataset", "string", "",
              "dataset for validation (greedy policy); empty: none", read_validation_dataset,
              write_unless_empty("validation_dataset", &TrainingSpec::validation_dataset)),
          int_field("validate_every", &TrainingSpec::validate_every,
                    "validate every k episodes (and after the last)", must_be_positive),
          int_field("validation_folds", &TrainingSpec::validation_folds, "validation folds",
                    must_be_positive),
          int_field("validation_images_per_fold", &TrainingSpec::validation_images_per_fold,
                    "images per validation fold", must_be_positive),
          outside_the_computation(custom_field<TrainingSpec>(
              "checkpoint", "path", "(required)",
              "where the best policy checkpoint is written; relative to this file (a policy "
              "slot reads it back with params.checkpoint, resolved alike)",
              [](const YamlMap& t, TrainingSpec& tr, const Experiment& e) {
                tr.checkpoint = resolve_experiment_path(e.base_dir, t.get_string("checkpoint"));
              },
              write_path("checkpoint", &TrainingSpec::checkpoint))),
      },
      &TrainingSpec::present,
      check_validate_every};
  return section;
}

// ---- sweep -----------------------------------------------------------------------------

void read_sweep_key(const YamlMap& sw, SweepSpec& sp, const Experiment&) {
  sp.key = sw.get_string("key");
  for (const char* own : {"sweep", "experiment", "output_dir", "extends", "schema_version"})
    if (sp.key == own || sp.key.rfind(std::string(own) + ".", 0) == 0)
      throw sw.error("key", "'" + sp.key + "' is set by the sweep itself; sweep another key");
}

void read_sweep_values(const YamlMap& sw, SweepSpec& sp, const Experiment&) {
  sp.values = sw.get_string_list("values");
  if (sp.values.empty()) throw sw.error("values", "expected at least one value");
  for (size_t i = 0; i < sp.values.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (sp.values[i] == sp.values[j])
        throw sw.error("values", "'" + sp.values[i] + "' is listed twice");
}

void read_sweep_metric(const YamlMap& sw, SweepSpec& sp, const Experiment& e) {
  sp.metric = sw.get_string("metric", Metric::recall_at(e.protocol.rounds).name());
  const std::optional<Metric> m = Metric::parse(sp.metric);
  bool known_metric =
      m && !m->about_bound() &&
      (m->is_auc() || (m->kind == Metric::Kind::recall && m->k == e.protocol.rounds));
  for (int k : e.protocol.recall_at)
    known_metric = known_metric || (m && *m == Metric::recall_at(k));
  if (!known_metric)
    throw sw.error("metric",
                   "expected AUC or R@K for a K of protocol.recall_at, got '" + sp.metric + "'");
}

// A default is chosen on validation data, never on a test split: only generated train and
// val subsets can be shown to be that.
void check_sweep_judges_on_validation(const YamlMap& sw, SweepSpec&, const Experiment& e) {
  std::vector<std::string> judged = e.evaluate;
  if (e.policy_training.present && !e.policy_training.validation_dataset.empty())
    judged.push_back(e.policy_training.validation_dataset);
  for (const std::string& name : judged) {
    const DatasetSpec& d = e.dataset(name);
    if (!d.has_generate || (d.generate.subset != "val" && d.generate.subset != "train"))
      throw sw.error("key", "a sweep chooses on validation data, but evaluated dataset '" + name +
                                "' is " +
                                (d.has_generate ? "the " + d.generate.subset + " subset"
                                                : "read from a path, not generated") +
                                "; evaluate generated val (or train) subsets");
  }
}

const Section<SweepSpec>& sweep_section() {
  static const Section<SweepSpec> section{
      {
          custom_field<SweepSpec>("key", "string", "(required)",
                                  "the dotted key that changes, as --set names it (e.g. "
                                  "vision.params.batch_size)",
                                  read_sweep_key, write_member("key", &SweepSpec::key)),
          custom_field<SweepSpec>(
              "values", "list", "(required)",
              "its values, each run into <output_dir>/<experiment>/<key>_<value>/",
              read_sweep_values, write_member("values", &SweepSpec::values)),
          custom_field<SweepSpec>("metric", "string", "R@<T>",
                                  "what sweep.md compares: R@K for a K of protocol.recall_at, or "
                                  "AUC (curio-train: R@T, the validation recall that picks "
                                  "checkpoints)",
                                  read_sweep_metric, write_member("metric", &SweepSpec::metric)),
      },
      &SweepSpec::present,
      check_sweep_judges_on_validation};
  return section;
}

// ---- outputs ---------------------------------------------------------------------------

void read_reference(const YamlMap& o, Experiment& e, const Experiment&) {
  if (!o.has("reference")) return;
  e.reference = resolve_experiment_path(e.base_dir, o.get_string("reference"));
  std::error_code ec;
  const bool there = fs::is_regular_file(e.reference, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw o.error("reference", "cannot read '" + e.reference + "': " + ec.message());
  if (!there) throw o.error("reference", "no such file '" + e.reference + "'");
}

const Section<Experiment>& outputs_section() {
  static const Section<Experiment> section{{
      bool_field("tables", &Experiment::write_tables, "Markdown and LaTeX tables"),
      bool_field("plots", &Experiment::write_plots, "PNG and SVG plots"),
      custom_field<Experiment>("reference", "path", "",
                               "numbers to print beside the results in report.html (e.g. the "
                               "paper's Table 1: experiments/paper_table1.yaml), relative to the "
                               "experiment file",
                               read_reference, write_path("reference", &Experiment::reference)),
  }};
  return section;
}

// ---- the document ---------------------------------------------------------------------

void read_schema_version(const YamlMap& doc, Experiment&, const Experiment&) {
  const long long version = doc.get_int("schema_version");
  if (version != 1)
    throw doc.error("schema_version",
                    "this curio reads schema_version 1, got " + std::to_string(version));
}

void read_name(const YamlMap& doc, Experiment& e, const Experiment&) {
  e.name = doc.get_string("experiment");
  // The name is a folder below output_dir (curio/engine/config/path_names.hpp).
  if (const std::string why = path_component_problem(e.name); !why.empty())
    throw doc.error("experiment", "'" + e.name + "' " + why +
                                      "; it names the results folder <output_dir>/<experiment>, "
                                      "so it must be one plain folder name");
}

// After `seed`: a list replaces it, its first entry standing for the run.
void read_seeds(const YamlMap& doc, Experiment& e, const Experiment&) {
  if (!doc.has("seeds")) {
    e.seeds = {e.seed};
    return;
  }
  const YAML::Node list = doc.required("seeds");
  if (!list.IsSequence() || list.size() == 0)
    throw doc.error("seeds", "expected a non-empty list of integers");
  for (size_t i = 0; i < list.size(); ++i) {
    const long long v = yaml_as_int(doc.file(), list[i], "seeds[" + std::to_string(i) + "]");
    if (v < 0) throw doc.error("seeds", "seeds[" + std::to_string(i) + "] must be >= 0");
    if (std::find(e.seeds.begin(), e.seeds.end(), static_cast<uint64_t>(v)) != e.seeds.end())
      throw doc.error("seeds", "seed " + std::to_string(v) + " is listed twice");
    e.seeds.push_back(static_cast<uint64_t>(v));
  }
  e.seed = e.seeds.front();
}

void must_be_thread_count(const YamlMap& doc, const std::string& key, long long v) {
  if (v < 0) throw doc.error(key, "must be 0 (one per core) or positive");
}

void read_output_dir(const YamlMap& doc, Experiment& e, const Experiment&) {
  e.output_dir = doc.get_string("output_dir", e.output_dir);
  // "" would silently mean the working directory.
  if (e.output_dir.empty())
    throw doc.error("output_dir",
                    "is empty; name a folder (the default is '" + Experiment{}.output_dir + "')");
}

void read_outputs(const YamlMap& doc, Experiment& e, const Experiment&) {
  if (!doc.has("outputs")) return;
  const YamlMap o(doc.file(), doc.required("outputs"), "outputs", outputs_section().keys());
  outputs_section().read(o, e, e);
}

// Prefixes each key of `docs` with `prefix` and a dot.
std::vector<FieldDoc> below(const std::string& prefix, std::vector<FieldDoc> docs) {
  for (FieldDoc& d : docs) d.key = prefix + "." + d.key;
  return docs;
}

std::vector<Field<Experiment>> document_fields() {
  using E = Experiment;
  std::vector<Field<E>> f = {
      custom_field<E>("schema_version", "integer", "(required)",
                      "experiment file format; must be 1", read_schema_version,
                      [](const E&, nlohmann::ordered_json& out) { out["schema_version"] = 1; }),
      outside_the_computation(custom_field<E>("experiment", "string", "(required)",
                                              "name; results go to <output_dir>/<experiment>/",
                                              read_name, write_member("experiment", &E::name))),
      custom_field<E>(
          "extends", "path", "",
          "a base file whose top-level keys this file's keys replace (one level)",
          // Applied before the fields are read: what it brought is in theirs.
          [](const YamlMap&, E&, const E&) {}, writes_nothing<E>()),
      int_field("seed", &E::seed, "master seed; every fold, image and plug-in seed derives from it",
                {}, {0, kMaxSeed}),
      custom_field<E>("seeds", "list of integers", "",
                      "run the whole protocol once per seed (replaces seed); the summary spans "
                      "seeds x folds",
                      read_seeds,
                      [](const E& e, nlohmann::ordered_json& out) {
                        if (e.seeds.size() > 1) out["seeds"] = e.seeds;  // else `seed` says it
                      }),
      outside_the_computation(
          int_field("threads", &E::threads,
                    "worker threads for folds (0: one per core); results do not depend on it",
                    must_be_thread_count)),
      outside_the_computation(custom_field<E>(
          "output_dir", "path", E{}.output_dir,
          "where results/<experiment>/ is written (relative to the working directory)",
          read_output_dir, write_member("output_dir", &E::output_dir))),
      custom_field<E>("datasets", "mapping", "(required)",
                      "named datasets; each a path, or how to generate it", read_datasets,
                      write_datasets),
      custom_field<E>("evaluate", "list of strings", "(required)",
                      "dataset names to evaluate every policy on", read_evaluate,
                      write_member("evaluate", &E::evaluate)),
      section_field("protocol", &E::protocol, protocol_section(),
                    "evaluation protocol (paper section 5.2)"),
      section_field("vision_training", &E::vision_training, vision_training_section(),
                    "visual-system updates after each image (paper appendix); formerly "
                    "`training:`"),
      section_field("vision_pretraining", &E::vision_pretraining, vision_pretraining_section(),
                    "start every fold with a visual system trained on a dataset's true labels "
                    "(Ours-Partial); formerly `pretrain:`"),
      custom_field<E>("vision", "slot", "(required)",
                      "visual-system plug-in: {type: NAME | path: FILE, params: {...}}",
                      read_vision,
                      [](const E& e, nlohmann::ordered_json& out) {
                        out["vision"] = slot_json(e.vision, false);
                      }),
      custom_field<E>("oracle", "slot", "{type: clevr}", "Oracle plug-in", read_oracle,
                      [](const E& e, nlohmann::ordered_json& out) {
                        out["oracle"] = slot_json(e.oracle, false);
                      }),
      custom_field<E>("policies", "list of slots", "(required)",
                      "question policies, each {label, type | path, params}", read_policies,
                      write_policies),
      section_field("policy_training", &E::policy_training, policy_training_section(),
                    "curio-train only: Algorithm 2 for one learning policy; formerly `train:`"),
      section_field("sweep", &E::sweep, sweep_section(),
                    "the experiment (curio-run) or the training (curio-train) once per value of "
                    "one key, to choose a default on validation data (evaluated and validation "
                    "datasets must be generated train or val subsets)"),
      outside_the_computation(custom_field<E>(
          "outputs", "mapping", "", "what to write besides the CSVs and summary.json", read_outputs,
          [](const E& e, nlohmann::ordered_json& out) {
            out["outputs"] = outputs_section().write(e);
          })),
  };
  for (Field<E>& field : f) {
    if (field.doc.key == "datasets") field.children = below("*", dataset_section().docs());
    if (field.doc.key == "outputs") field.children = outputs_section().docs();
  }
  return f;
}

}  // namespace

const Section<Experiment>& experiment_document() {
  static const Section<Experiment> section{document_fields()};
  return section;
}

}  // namespace curio
