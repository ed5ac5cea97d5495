// SPDX-License-Identifier: MIT
// curio/program.hpp: functional programs in CLEVR 1.0's JSON layout.
#pragma once

#include <string>
#include <vector>

namespace curio {

/// One node: a function, the indices of earlier nodes it reads, and its literal arguments
/// (CLEVR's `function`, `inputs`, `value_inputs`).
struct ProgramNode {
  std::string function;
  std::vector<int> inputs;
  std::vector<std::string> value_inputs;

  bool operator==(const ProgramNode& o) const {
    return function == o.function && inputs == o.inputs && value_inputs == o.value_inputs;
  }
};

/// Nodes in topological order; the last node's output is the answer.
using Program = std::vector<ProgramNode>;

/// Human-readable nested form, e.g. "query_shape(unique(filter_color[red](scene())))".
inline std::string program_to_string(const Program& program, int node = -1) {
  if (program.empty()) return "";
  if (node < 0) node = static_cast<int>(program.size()) - 1;
  const ProgramNode& n = program[node];
  std::string s = n.function;
  if (!n.value_inputs.empty()) {
    s += "[";
    for (size_t i = 0; i < n.value_inputs.size(); ++i) s += (i ? "," : "") + n.value_inputs[i];
    s += "]";
  }
  s += "(";
  for (size_t i = 0; i < n.inputs.size(); ++i)
    s += (i ? ", " : "") + program_to_string(program, n.inputs[i]);
  return s + ")";
}

}  // namespace curio
