// SPDX-License-Identifier: MIT
// curio/engine/generate.hpp: rendering an embedded synthetic split into a dataset directory.
#pragma once

#include <string>

#include <curio/engine/experiment.hpp>

namespace curio {

/// Renders `spec.count` images of `spec.split` into `directory` (images/ and scenes.json),
/// the same bytes for the same spec. The subset name and seed select disjoint scene
/// streams, so train, val and test never share a scene. Writes into a temporary sibling
/// directory and renames it, so an interrupted run leaves no half dataset behind.
void generate_dataset(const GenerateSpec& spec, const std::string& directory);

}  // namespace curio
