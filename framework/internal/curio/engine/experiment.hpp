// SPDX-License-Identifier: MIT
// curio/engine/experiment.hpp: experiment files (YAML), validated against one key table.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <curio/engine/rollout_options.hpp>
#include <curio/params.hpp>

namespace curio {

/// One plug-in slot: `type:` (a registry name) or `path:` (a .so file), never both.
struct PluginSlot {
  std::string label;    ///< display name (policies); defaults to the type
  std::string type;
  std::string path;     ///< resolved against the experiment file's directory
  YAML::Node params;    ///< the raw `params:` mapping (validated against the plug-in's specs)
  std::string file;     ///< the YAML file the slot came from, for located errors
  std::string where;    ///< file:line:column of the slot
};

/// How to render an embedded synthetic dataset when its path does not exist yet.
struct GenerateSpec {
  std::string split;        ///< standard | novel | mixed
  std::string subset;       ///< train | val | test
  int count = 0;
  uint64_t seed = 0;
  int width = 480;
  int height = 320;
};

/// A dataset declared under `datasets:`.
struct DatasetSpec {
  std::string name;
  std::string path;          ///< a curio dataset directory (scenes.json + images/)
  bool has_generate = false;
  GenerateSpec generate;
  std::string schema;        ///< schema name or file; empty: from scenes.json / the split
  std::string where;
};

/// The evaluation protocol (paper section 5.2) and the dialog budget.
struct Protocol {
  int folds = 12;
  int images_per_fold = 50;
  int rounds = 50;                       ///< T
  std::vector<int> recall_at{10, 20, 50};
  DialogEnd dialog_end = DialogEnd::all_known;
  double threshold_floor = 0.9;          ///< tau_i = max(floor, exp(-i/n))
  int recognition_every = 5;             ///< visual-recognition accuracy every k images
  /// A dataset smaller than folds x images_per_fold gets floor(size / folds) images per
  /// fold instead of an error (real data of any size, e.g. the 30 shared CLEVR renders).
  bool fit_to_data = false;
};

/// "Ours-Partial": the visual system starts every fold trained on another dataset's true
/// labels (the `pretrain:` section), e.g. Standard's, when it is tested on Mixed.
struct VisionPretraining {
  bool present = false;
  std::string dataset;           ///< whose true labels
  int steps = 300;               ///< Adam steps, once, before the evaluation
  double learning_rate = 3e-4;
};

/// Algorithm 2: how curio-train trains a learning policy (the `train:` section).
struct TrainingSpec {
  bool present = false;
  std::string policy;              ///< label of the policy slot to train
  std::string dataset;             ///< episodes are sampled from this dataset
  int episodes = 200;
  int images_per_episode = 100;
  /// Episodes per update (synchronous A2C): run in parallel from one policy state, their
  /// gradients averaged in episode order, so the result does not depend on who ran them.
  int batch_episodes = 1;
  std::string validation_dataset;  ///< empty: no validation
  int validate_every = 10;         ///< episodes
  int validation_folds = 2;
  int validation_images_per_fold = 50;
  std::string checkpoint;          ///< where the best policy checkpoint is written
};

/// `sweep:` (curio-run): the experiment once per value of one key, to choose a default on
/// validation data (curio/engine/sweep.hpp).
struct SweepSpec {
  bool present = false;
  std::string key;                  ///< dotted, as --set takes it
  std::vector<std::string> values;  ///< as written
  std::string metric;               ///< R@K or AUC
};

struct Experiment {
  std::string file;        ///< the experiment file as given
  std::string extends_file;  ///< the file named by `extends:`, resolved ("" when none)
  std::string base_dir;    ///< its directory
  std::string name;
  uint64_t seed = 0;
  /// `seeds: [...]`: the whole protocol once per seed (results in seed_<s>/ directories,
  /// summarised over seeds x folds); else just `seed`.
  std::vector<uint64_t> seeds;
  int threads = 0;         ///< 0: one per core
  std::string output_dir = "results";
  std::vector<DatasetSpec> datasets;
  std::vector<std::string> evaluate;
  Protocol protocol;
  VisionTraining training;
  VisionPretraining pretrain;
  PluginSlot vision, oracle;
  std::vector<PluginSlot> policies;
  TrainingSpec train;
  SweepSpec sweep;
  bool write_tables = true;
  bool write_plots = true;
  std::string reference;   ///< outputs.reference, absolute: numbers shown beside the results
  YAML::Node resolved;     ///< the document after extends and --set, for the manifest

  const DatasetSpec& dataset(const std::string& name) const;
};

/// One documented key of the experiment schema.
struct ExperimentKey {
  const char* path;      ///< dotted; "*" stands for any dataset name, "[]" for list items
  const char* type;
  const char* default_value;
  const char* meaning;
};
/// Every key an experiment file may contain (experiments/KEYS.md is generated from it).
const std::vector<ExperimentKey>& experiment_keys();
/// experiments/KEYS.md's text.
std::string experiment_keys_markdown();

/// Reads an experiment file, applies `extends:` (one level) and then each "key=value" of
/// `overrides` (dotted keys, list items by index: policies.0.params.x=1; values are YAML),
/// and validates everything. Every violation is a ConfigError naming file:line:column.
Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides);

/// Checks a `params:` mapping against a plug-in's specs and fills every declared key
/// (defaults for absent ones). Unknown keys, missing required keys and wrong types are
/// located errors that list the known keys.
std::map<std::string, ParamValue> validate_params(const std::vector<ParamSpec>& specs,
                                                  const YAML::Node& params,
                                                  const std::string& file,
                                                  const std::string& where_path,
                                                  const std::string& base_dir);

}  // namespace curio
