// SPDX-License-Identifier: MIT
#include <curio/engine/config/path_names.hpp>

#include <cctype>
#include <map>

namespace curio {

std::string path_component_problem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name == "." || name == "..")
    return "is '" + name + "', which names a directory above or here";
  if (name.size() > 128) return "is longer than 128 bytes";
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '/') return "contains '/'";
    if (c == '\\') return "contains '\\'";
    if (u < 0x20 || u == 0x7f)
      return "contains a control character (byte " + std::to_string(u) + ")";
  }
  if (name.front() == '-') return "starts with '-' (it would read as an option)";
  if (name.front() == ' ' || name.back() == ' ') return "starts or ends with a space";
  return "";
}

std::string component_collision(const std::vector<NamedComponent>& names, const std::string& what) {
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < names.size(); ++i) {
    const auto [it, fresh] = first.emplace(names[i].component, i);
    if (fresh) continue;
    const NamedComponent& a = names[it->second];
    const NamedComponent& b = names[i];
    auto at = [](const NamedComponent& n) { return n.where.empty() ? "" : " (" + n.where + ")"; };
    return what + " '" + a.name + "'" + at(a) + " and '" + b.name + "'" + at(b) +
           " would share the results folder '" + b.component +
           "'; give them names that differ in letters or digits";
  }
  return "";
}

std::string label_directory(const std::string& label) {
  std::string d;
  for (char c : label) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      d += static_cast<char>(std::tolower(c));
    else if (!d.empty() && d.back() != '_')
      d += '_';
  }
  while (!d.empty() && d.back() == '_') d.pop_back();
  return d.empty() ? "policy" : d;
}

}  // namespace curio
