// SPDX-License-Identifier: MIT
// curio/engine/run/pretrain.hpp: a visual system that starts an episode already trained on the
// true labels of another dataset (the paper's "Ours-Partial", section 5.2).
#pragma once

#include <string>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>

namespace curio {

/// Every object's true labels of `source`, mapped by concept and state NAME into `target`
/// (the schema the visual system predicts). A concept of `target` that `source` lacks gets
/// no labels (-1); a source state that `target` lacks is a ConfigError naming both, since
/// its objects could not be labelled honestly. Examples point into `source.view`.
TrainingRequest true_label_request(const Dataset& source, const AttributeSchema& target,
                                   const std::string& where);

/// Trains a fresh visual system of `target` schema (seeded by `seed`) once, on every true
/// label of `source`, for spec.steps steps at spec.learning_rate, and returns its
/// save_state(). Throws ConfigError when the plug-in has no state to save.
std::string pretrain_vision(const BoundPlugin& vision, const Dataset& source,
                            const AttributeSchema& target, const VisionPretraining& spec,
                            uint64_t seed);

}  // namespace curio
