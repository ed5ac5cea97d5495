// SPDX-License-Identifier: MIT
// curio/engine/config/experiment.hpp: experiment files (YAML), read and validated by one field
// table per section (curio/engine/config/config_fields.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <curio/engine/config/rollout_options.hpp>
#include <curio/params.hpp>

namespace curio {

/// One plug-in slot: `type:` (a registry name) or `path:` (a .so file), never both.
struct PluginSlot {
  std::string label;  ///< display name (policies); defaults to the type
  std::string type;
  std::string path;   ///< resolved against the experiment file's directory
  YAML::Node params;  ///< the raw `params:` mapping (validated against the plug-in's specs)
  std::string file;   ///< the YAML file the slot came from, for located errors
  std::string where;  ///< file:line:column of the slot
};

/// How to render an embedded synthetic dataset when its path does not exist yet.
struct GenerateSpec {
  std::string split;            ///< standard | novel | mixed
  std::string subset = "test";  ///< train | val | test
  int count = 0;                ///< read with the subset's size as its default
  uint64_t seed = 2018;
  int width = 480;
  int height = 320;
};

/// A dataset declared under `datasets:`.
struct DatasetSpec {
  std::string name;
  std::string path;  ///< a curio dataset directory (scenes.json + images/)
  bool has_generate = false;
  GenerateSpec generate;
  std::string schema;  ///< schema name or file; empty: from scenes.json / the split
  std::string where;
};

/// The evaluation protocol (paper section 5.2) and the dialog budget.
struct Protocol {
  int folds = 12;
  int images_per_fold = 50;
  // The dialog's keys, each defaulting to DialogSettings' (what Experiment::dialog_settings
  // hands the rollout, with vision_training:).
  int rounds = DialogSettings{}.rounds;  ///< T
  std::vector<int> recall_at{10, 20, 50};
  DialogEnd dialog_end = DialogSettings{}.dialog_end;
  double threshold_floor = DialogSettings{}.threshold_floor;  ///< tau_i = max(floor, exp(-i/n))
  /// The target's description names the asked concept too (ComposerOptions).
  bool describe_asked_concept = DialogSettings{}.composer.describe_asked_concept;
  int recognition_every = 5;  ///< visual-recognition accuracy every k images
  /// A dataset smaller than folds x images_per_fold gets floor(size / folds) images per
  /// fold instead of an error (real data of any size, e.g. the 30 shared CLEVR renders).
  bool fit_to_data = false;
};

/// "Ours-Partial": the visual system starts every fold trained on another dataset's true
/// labels (the `vision_pretraining:` section, formerly `pretrain:`), e.g. Standard's, when it is
/// tested on Mixed.
struct VisionPretraining {
  bool present = false;
  std::string dataset;  ///< whose true labels
  int steps = 300;      ///< Adam steps, once, before the evaluation
  double learning_rate = 3e-4;
};

/// Algorithm 2: how curio-train trains a learning policy (the `policy_training:` section,
/// formerly `train:`).
struct TrainingSpec {
  bool present = false;
  std::string policy;   ///< label of the policy slot to train
  std::string dataset;  ///< episodes are sampled from this dataset
  int episodes = 200;
  int images_per_episode = 100;
  /// Episodes per update (synchronous A2C): run in parallel from one policy state, their
  /// gradients averaged in episode order, so the result does not depend on who ran them.
  int batch_episodes = 1;
  std::string validation_dataset;  ///< empty: no validation
  int validate_every = 10;         ///< episodes
  int validation_folds = 2;
  int validation_images_per_fold = 50;
  /// Where the best policy checkpoint is written, resolved by resolve_experiment_path as the
  /// host resolves a policy slot's params.checkpoint (a param of type path) that reads it
  /// back, so that the same text in both names the same file.
  std::string checkpoint;
};

/// `sweep:` (curio-run): the experiment once per value of one key, to choose a default on
/// validation data (curio/engine/sweep/sweep.hpp).
struct SweepSpec {
  bool present = false;
  std::string key;                  ///< dotted, as --set takes it
  std::vector<std::string> values;  ///< as written
  std::string metric;               ///< R@K or AUC
};

struct Experiment {
  std::string file;          ///< the experiment file as given
  std::string extends_file;  ///< the file named by `extends:`, resolved ("" when none)
  std::string base_dir;      ///< its directory
  std::string name;
  uint64_t seed = 0;
  /// `seeds: [...]`: the whole protocol once per seed (results in seed_<s>/ directories,
  /// summarised over seeds x folds); else just `seed`.
  std::vector<uint64_t> seeds;
  int threads = 0;  ///< 0: one per core
  std::string output_dir = "results";
  std::vector<DatasetSpec> datasets;
  std::vector<std::string> evaluate;
  Protocol protocol;
  VisionTraining vision_training;        ///< `vision_training:` (formerly `training:`)
  VisionPretraining vision_pretraining;  ///< `vision_pretraining:` (formerly `pretrain:`)
  PluginSlot vision, oracle;
  std::vector<PluginSlot> policies;
  TrainingSpec policy_training;  ///< `policy_training:` (formerly `train:`)
  SweepSpec sweep;
  bool write_tables = true;
  bool write_plots = true;
  std::string reference;  ///< outputs.reference, absolute: numbers shown beside the results
  /// The document after extends and --set, sections under their current names, for the
  /// manifest (the computation hash spells them as before: hashed_section_name).
  YAML::Node resolved;

  /// How this file spells the section named `current` ("policy_training" or, in a file
  /// that still uses it, "train"), so that messages name the keys as the user wrote them.
  std::string section_key(const std::string& current) const;
  /// The spelling of each renamed section this file uses under its old name.
  std::map<std::string, std::string> old_section_names;

  const DatasetSpec& dataset(const std::string& name) const;
  /// How every dialog of this experiment runs: protocol.rounds, dialog_end,
  /// threshold_floor and describe_asked_concept, and vision_training:.
  DialogSettings dialog_settings() const;
};

/// One documented key of the experiment schema, from the field tables.
struct ExperimentKey {
  std::string path;  ///< dotted; "*" stands for any dataset name
  std::string type;
  std::string default_value;
  std::string meaning;
  bool affects_results = true;  ///< false: left out of the computation hash
};
/// Every key an experiment file may contain, in table order (KEYS.md lists them).
const std::vector<ExperimentKey>& experiment_keys();
/// experiments/KEYS.md's text.
std::string experiment_keys_markdown();

/// The configuration a run used, typed, as the field tables write it back: every key with
/// its value after `extends`, `--set` and the defaults (numbers and booleans as such, paths
/// absolute, sections under their current names; a slot's params as written). Reading it
/// back as an experiment file gives the same Experiment. manifest.json and run.json record
/// it; the computation hash is taken of the text as written (computation_hash).
nlohmann::ordered_json resolved_config(const Experiment& e);

/// A `protocol:` mapping read by its field table as an experiment file's is: keys left out
/// take Protocol{}'s defaults, and a value no experiment file could hold is a ConfigError
/// naming `source` (curio-report reads a manifest's recorded protocol so).
Protocol read_protocol(const YAML::Node& protocol, const std::string& source);

/// Reads an experiment file, applies `extends:` (one level) and then each "key=value" of
/// `overrides` (dotted keys, list items by index: policies.0.params.x=1; values are YAML),
/// and validates everything. Every violation is a ConfigError naming file:line:column.
/// A section under its old name (training:, pretrain:, train:) is read as the renamed one,
/// with one warning per file; --set takes either name.
Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace curio
