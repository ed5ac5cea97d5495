// SPDX-License-Identifier: MIT
// curio/visual_system.hpp: the visual-system plug-in interface (frozen features plus one
// trainable classifier per attribute concept).
#pragma once

#include <string>
#include <vector>

#include <curio/beliefs.hpp>
#include <curio/image.hpp>
#include <curio/params.hpp>
#include <curio/schema.hpp>

namespace curio {

/// One training label set: an object of an image and, per concept, the state the agent's
/// final memory holds one-hot (-1 where the entry is not one-hot).
struct TrainingExample {
  const ImageRef* image = nullptr;
  int object = 0;
  std::vector<int> labels;
};

/// One update of the classifiers after an image (docs/semantics.md, Visual-system training).
struct TrainingRequest {
  std::vector<TrainingExample> examples;
  std::vector<bool> concept_active;  ///< per concept: train it now (it has 5 x n_a labels)
  int steps = 50;                    ///< gradient steps
  double learning_rate = 1e-4;       ///< Adam step size for this update
};

/// Predicts attribute distributions for object boxes.
/// One instance per fold. Call order: configure, prepare (each dataset it will see),
/// then per episode reset, and predict/train in any order.
class VisualSystem {
 public:
  VisualSystem() = default;
  VisualSystem(const VisualSystem&) = delete;
  VisualSystem& operator=(const VisualSystem&) = delete;
  virtual ~VisualSystem() = default;

  virtual std::vector<ParamSpec> param_specs() const { return {}; }
  /// Called once with validated parameters and the schema it must predict.
  virtual void configure(const PluginConfig& config, const AttributeSchema& schema) = 0;
  /// Computes (or loads from cache) the frozen features of every box of `dataset`.
  virtual void prepare(const DatasetRef& dataset) = 0;
  /// Re-initialises every classifier from `seed` (the start of an episode or fold).
  virtual void reset(uint64_t seed) = 0;
  /// Distributions for every box of `image` (a prepared image); `out` has K rows.
  virtual void predict(const ImageRef& image, VisualGraph& out) = 0;
  /// Trains the active concepts' classifiers on `request.examples`.
  virtual void train(const TrainingRequest& request) = 0;
  /// Classifier weights as bytes (features are frozen and not included).
  virtual std::string save_state() const { return {}; }
  virtual void load_state(const std::string& bytes) { (void)bytes; }
};

}  // namespace curio
