// SPDX-License-Identifier: MIT
// The field table of an experiment file's document, and through it every section's
// (experiment_fields.cpp). Internal to curio_engine: experiment.cpp reads files with it.
#pragma once

#include <curio/engine/config/config_fields.hpp>
#include <curio/engine/config/experiment.hpp>

namespace curio {

/// The top-level keys of an experiment file, in the order they are read and documented.
const Section<Experiment>& experiment_document();

}  // namespace curio
