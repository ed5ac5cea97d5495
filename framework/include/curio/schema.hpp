// SPDX-License-Identifier: MIT
// curio/schema.hpp: attribute concepts and their states (docs/semantics.md, Attribute schemas).
#pragma once

#include <string>
#include <vector>

namespace curio {

/// One attribute concept, e.g. color with states {gray, red, ...}.
struct Concept {
  std::string name;                 ///< snake_case, used in program functions (filter_<name>)
  std::vector<std::string> states;  ///< state names, in the order of belief vectors
  int size() const { return static_cast<int>(states.size()); }
  /// Index of a state name, or -1.
  int index_of(const std::string& state) const {
    for (int i = 0; i < size(); ++i)
      if (states[i] == state) return i;
    return -1;
  }
};

/// The concepts of an environment. Concepts are kept in the order questions name them as
/// adjectives ("small red metal cube": size, color, material, shape); the noun concept
/// (shape, or ARID's object) is spoken last and replaced by "thing" when unknown.
struct AttributeSchema {
  std::string name;               ///< e.g. "standard"
  std::vector<Concept> concepts;  ///< adjective order
  int noun = -1;                  ///< index of the noun concept, or -1 when there is none

  int num_concepts() const { return static_cast<int>(concepts.size()); }
  /// Index of a concept name, or -1.
  int index_of(const std::string& concept_name) const {
    for (int i = 0; i < num_concepts(); ++i)
      if (concepts[i].name == concept_name) return i;
    return -1;
  }
  /// Total number of states over all concepts.
  int total_states() const {
    int n = 0;
    for (const auto& c : concepts) n += c.size();
    return n;
  }
};

}  // namespace curio
