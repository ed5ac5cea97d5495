// SPDX-License-Identifier: MIT
// curio/engine/results/manifest.hpp: what a results directory records about the run that made it
// (docs/results-format.md): the configuration, its hash, the code and the machine.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>

namespace curio {

/// Hash of what changes the computation: the resolved configuration without the keys that
/// only say where files go or how fast they are made (experiment name, output_dir,
/// threads, outputs, policy_training.checkpoint). Two runs with equal hashes and equal code write
/// equal results; resume and merge compare it.
std::string computation_hash(const Experiment& e);

/// Identity of the code that computes: curio's version and the SHA-256 of the running
/// executable and of every bound plug-in file.
std::string code_identity(const std::vector<const BoundPlugin*>& plugins);

/// A manifest's recorded "config" (or a part of it: resolved_config, experiment.hpp) as YAML
/// that the field tables read back to the same values. Manifests written before the
/// configuration was typed hold every scalar as its text, and read alike.
YAML::Node config_yaml(const nlohmann::ordered_json& config);

/// A plug-in's manifest entry: label, name, kind, version, ABI, file, SHA-256, params.
nlohmann::ordered_json plugin_identity(const BoundPlugin& b, const std::string& label);

/// A dataset's manifest entry.
nlohmann::ordered_json dataset_identity(const Dataset& d, int images_per_fold);

/// The state of the source tree curio was built from: its git commit and whether tracked
/// files differ from it. The tree is $CURIO_SOURCE_TREE when set (empty: not checked),
/// else the directory curio was built from. `known` is false without git or a repository.
struct SourceState {
  std::string tree;
  std::string commit;
  bool clean = false;
  bool known = false;
};
SourceState source_state();

/// The current UTC time as ISO 8601; the host name; the CPU model.
std::string utc_now();
std::string host_name();
std::string cpu_model();

}  // namespace curio
