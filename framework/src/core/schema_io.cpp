// SPDX-License-Identifier: MIT
// Attribute schemas from YAML data files (curio/core/schema_io.hpp).
#include <curio/core/schema_io.hpp>

#include <cstdlib>
#include <filesystem>
#include <set>

#include <curio/core/yaml_reader.hpp>

namespace curio {
namespace fs = std::filesystem;

namespace {

// A schema's names become words of questions, CSV cells and table headers: each must be one
// printable line (a newline in a state would split every row that names it).
void require_printable(const YamlMap& m, const std::string& key, const std::string& text) {
  if (text.empty()) throw m.error(key, "must not be empty");
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      throw m.error(key,
                    "holds a control character (a line break, tab or the like); names "
                    "must be one printable line");
}

}  // namespace

std::shared_ptr<const AttributeSchema> read_schema_file(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const YamlMap doc(path, root, "", {"schema_version", "name", "noun", "concepts"});
  if (doc.get_int("schema_version") != 1)
    throw doc.error("schema_version", "this curio reads schema_version 1");
  auto schema = std::make_shared<AttributeSchema>();
  schema->name = doc.get_string("name");
  require_printable(doc, "name", schema->name);
  const YAML::Node concepts = doc.required("concepts");
  if (!concepts.IsSequence() || concepts.size() == 0)
    throw doc.error("concepts", "expected a non-empty list of {name, states}");
  std::set<std::string> concept_names;
  for (size_t i = 0; i < concepts.size(); ++i) {
    const YamlMap c(path, concepts[i], "concepts[" + std::to_string(i) + "]", {"name", "states"});
    Concept concept_entry;
    concept_entry.name = c.get_string("name");
    require_printable(c, "name", concept_entry.name);
    if (!concept_names.insert(concept_entry.name).second)
      throw c.error("name", "duplicate concept '" + concept_entry.name + "'");
    concept_entry.states = c.get_string_list("states");
    if (concept_entry.states.size() < 2)
      throw c.error("states", "a concept needs at least 2 states");
    std::set<std::string> seen;
    for (const auto& s : concept_entry.states) {
      require_printable(c, "states", s);
      if (!seen.insert(s).second) throw c.error("states", "duplicate state '" + s + "'");
    }
    schema->concepts.push_back(std::move(concept_entry));
  }
  if (doc.has("noun")) {
    const std::string noun = doc.get_string("noun");
    schema->noun = schema->index_of(noun);
    if (schema->noun < 0) throw doc.error("noun", "'" + noun + "' is not one of the concepts");
  }
  return schema;
}

std::string data_directory() {
  if (const char* env = std::getenv("CURIO_DATA_DIR"); env && *env) return env;
  // Run from the build tree (or tests): the source tree's experiments/ holds the data files.
  const fs::path source = fs::path(CURIO_SOURCE_DIR) / "experiments";
  if (fs::exists(source / "schemas")) return source.string();
  return CURIO_INSTALL_DATA_DIR;
}

std::shared_ptr<const AttributeSchema> load_schema(const std::string& name_or_path) {
  const fs::path p(name_or_path);
  if (p.extension() == ".yaml" || p.extension() == ".yml") return read_schema_file(name_or_path);
  const fs::path file = fs::path(data_directory()) / "schemas" / (name_or_path + ".yaml");
  if (!fs::exists(file)) {
    std::string known;
    if (fs::is_directory(file.parent_path()))
      for (const auto& e : fs::directory_iterator(file.parent_path()))
        if (e.path().extension() == ".yaml")
          known += (known.empty() ? "" : ", ") + e.path().stem().string();
    throw ConfigError("no schema named '" + name_or_path + "'; available: " + known +
                      " (or give a path ending in .yaml)");
  }
  return read_schema_file(file.string());
}

}  // namespace curio
