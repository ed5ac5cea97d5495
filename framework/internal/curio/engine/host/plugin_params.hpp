// SPDX-License-Identifier: MIT
// curio/engine/host/plugin_params.hpp: a slot's `params:` checked against the plug-in's specs.
// Paths among them are resolved like every path of the experiment file
// (resolve_experiment_path in curio/engine/config/config_fields.hpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <curio/params.hpp>

namespace curio {

/// Checks a `params:` mapping against a plug-in's specs and fills every declared key
/// (defaults for absent ones). Unknown keys, missing required keys and wrong types are
/// located errors that list the known keys.
std::map<std::string, ParamValue> validate_params(const std::vector<ParamSpec>& specs,
                                                  const YAML::Node& params, const std::string& file,
                                                  const std::string& where_path,
                                                  const std::string& base_dir);

}  // namespace curio
