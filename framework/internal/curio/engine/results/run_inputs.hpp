// SPDX-License-Identifier: MIT
// curio/engine/results/run_inputs.hpp: what a run reads besides its configuration, so that a
// result records what it was computed from (and resume and merge can refuse a change),
// and so that no output of a run can land on one of its inputs (files/output_guard.hpp).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/files/output_guard.hpp>  // NamedPath, and the guard every caller applies
#include <curio/engine/host/plugin_host.hpp>

namespace curio {

/// The inputs of a run: the experiment file and its `extends:` base, each dataset's folder,
/// every existing file a plug-in parameter of type path names (checkpoints, models) with its
/// sidecar "<file>.json", and each plug-in's shared object. `slots` are the bound plug-ins
/// with their slot names ("vision", "policies[1]").
std::vector<NamedPath> run_inputs(
    const Experiment& e, const std::vector<std::pair<std::string, const BoundPlugin*>>& slots,
    const std::vector<const Dataset*>& datasets);

/// The content identity of the inputs (run.json's "inputs"): for each dataset the SHA-256 of
/// its scenes.json and of every image, for each plug-in parameter file and sidecar its
/// SHA-256. Plug-in binaries are covered by the run's code identity.
nlohmann::ordered_json input_identity(const std::vector<NamedPath>& inputs,
                                      const std::vector<const Dataset*>& datasets);

/// "" when two "inputs" records agree, else the differences in words ("dataset 'tiny':
/// scenes.json changed (sha256 1a2b... -> 3c4d...)"), for resume and merge to refuse with.
std::string input_difference(const nlohmann::json& before, const nlohmann::json& now);

}  // namespace curio
