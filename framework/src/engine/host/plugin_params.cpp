// SPDX-License-Identifier: MIT
// A plug-in's params: mapping checked against its ParamSpecs (curio/engine/host/plugin_params.hpp).
#include <curio/engine/host/plugin_params.hpp>

#include <algorithm>

#include <curio/core/yaml_reader.hpp>
#include <curio/engine/config/config_fields.hpp>

namespace curio {

std::map<std::string, ParamValue> validate_params(const std::vector<ParamSpec>& specs,
                                                  const YAML::Node& params, const std::string& file,
                                                  const std::string& where_path,
                                                  const std::string& base_dir) {
  std::vector<std::string> known;
  bool open = false;
  for (const auto& s : specs) {
    if (s.name == kAnyOtherParam)
      open = true;
    else
      known.push_back(s.name);
  }
  std::map<std::string, ParamValue> out;
  YAML::Node node =
      params.IsDefined() && !params.IsNull() ? params : YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap())
    throw yaml_error(file, node, where_path + ": expected a mapping, got " + yaml_describe(node));
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    if (open && std::find(known.begin(), known.end(), key) == known.end()) {
      ParamValue v;
      v.type = ParamType::string;
      v.where = yaml_where(file, kv.second);
      v.quoted = yaml_is_quoted(kv.second);
      v.text = kv.second.IsScalar() ? kv.second.Scalar() : yaml_flow_text(kv.second);
      out[key] = v;
      continue;
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw yaml_error(file, kv.first,
                       "unknown key '" + key + "' in '" + where_path + "'" +
                           did_you_mean(key, known) +
                           " (known keys: " + (list.empty() ? "none" : list) + ")");
    }
  }
  for (const auto& spec : specs) {
    if (spec.name == kAnyOtherParam) continue;
    ParamValue v;
    v.type = spec.type;
    YAML::Node value = node[spec.name];
    if (value.IsDefined() && value.IsNull())
      throw yaml_error(file, value,
                       where_path + "." + spec.name + ": expected a " + param_type_name(spec.type) +
                           ", got nothing (leave the "
                           "key out for its default, " +
                           (spec.default_value.empty() ? "\"\"" : spec.default_value) + ")");
    if (!value.IsDefined()) {
      if (spec.required)
        throw yaml_error(file, node, "missing key '" + spec.name + "' in '" + where_path + "'");
      value = YAML::Node(spec.default_value);
      v.where = "default";
    } else {
      v.where = yaml_where(file, value);
      v.quoted = yaml_is_quoted(value);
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
    // The same resolution as every path key of the file (policy_training.checkpoint too).
    if (spec.type == ParamType::path && v.where != "default")
      v.text = resolve_experiment_path(base_dir, v.text);
    out[spec.name] = v;
  }
  return out;
}

}  // namespace curio
