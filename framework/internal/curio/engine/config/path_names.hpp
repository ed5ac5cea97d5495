// SPDX-License-Identifier: MIT
// curio/engine/config/path_names.hpp: the one rule for configuration names that become parts of an
// output path (dataset names, the experiment name, policy labels, sweep values).
//
// Every such name becomes exactly one path component below the output directory, so no
// configuration can name a file outside it. A name is either used as it is, when it is a
// safe component (dataset and experiment names), or mapped to one (policy labels, by
// label_directory); either way, two names that land on one component are refused.
#pragma once

#include <string>
#include <vector>

namespace curio {

/// Empty when `name` may be used as one path component unchanged; otherwise why not
/// ("is empty", "contains '/'", ...). Safe: 1..128 bytes, not "." or "..", no '/', '\\',
/// NUL or other control character, no leading '-' or whitespace, no trailing whitespace.
std::string path_component_problem(const std::string& name);

/// A policy label as its directory name: lower case letters and digits, every other run
/// of characters one '_' ("Entropy+Context" -> "entropy_context"); "policy" when nothing is left.
std::string label_directory(const std::string& label);

/// One name of a configuration and the component it becomes.
struct NamedComponent {
  std::string name;       ///< as written ("Entropy+Context")
  std::string component;  ///< the directory it becomes ("entropy_context")
  std::string where;      ///< "file:line:col" of the name, for messages
};

/// Empty when every component is distinct; otherwise a message naming the first two names
/// that share a component and the component itself. `what` is "policy labels" etc.
std::string component_collision(const std::vector<NamedComponent>& names, const std::string& what);

}  // namespace curio
