// SPDX-License-Identifier: MIT
// curio/core/schema_io.hpp: attribute schemas as YAML data files.
#pragma once

#include <memory>
#include <string>

#include <curio/schema.hpp>

namespace curio {

/// Reads a schema file (experiments/schemas/standard.yaml shows the format). Located
/// ConfigErrors for unknown keys, duplicate concepts or states, an unknown noun.
std::shared_ptr<const AttributeSchema> read_schema_file(const std::string& path);

/// A schema by name ("standard", "novel", "mixed", "clevr", "arid") from the data
/// directory, or by path when `name_or_path` ends in .yaml/.yml.
std::shared_ptr<const AttributeSchema> load_schema(const std::string& name_or_path);

/// Where curio's data files live: $CURIO_DATA_DIR, else the source tree when run from the
/// build tree, else the install prefix's share/curio.
std::string data_directory();

}  // namespace curio
