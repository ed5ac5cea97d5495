// SPDX-License-Identifier: MIT
// What fuzz_checkpoint and its seed generator share: the learned policy with every
// parameter at its default except hidden = 4 (a checkpoint of 190 KB instead of 1 MB; the
// branch widths are fixed) and random_init = true (no checkpoint to start from), and a
// two-tensor parameter set for the plain nn blob reader.
#pragma once

#include <string>

#include <curio/params.hpp>

#include <curio/learned/learned_policy.hpp>

namespace curio::fuzz {

inline PluginConfig small_learned_config(const Policy& p) {
  PluginConfig c;
  c.plugin_name = "learned";
  c.seed = 1;
  for (const ParamSpec& s : p.param_specs()) {
    ParamValue v;
    v.type = s.type;
    v.text = s.name == "hidden" ? "4" : s.name == "random_init" ? "true" : s.default_value;
    v.where = "default";
    if (s.type == ParamType::boolean) v.boolean = v.text == "true";
    if (s.type == ParamType::integer) v.integer = std::stoll(v.text), v.number = v.integer;
    if (s.type == ParamType::number) v.number = std::stod(v.text);
    c.values[s.name] = v;
  }
  return c;
}

/// Parameters "a" (2 x 3) and "b" (1 x 1): small blobs, so mutations reach every field.
struct SmallParameters {
  nn::Parameter a{"a", 2, 3}, b{"b", 1, 1};
  nn::ParameterSet set;
  SmallParameters() {
    set.add(a);
    set.add(b);
    a.value << 1, 2, 3, 4, 5, 6;
    b.value << -0.5;
  }
};

}  // namespace curio::fuzz
