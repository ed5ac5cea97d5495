// SPDX-License-Identifier: MIT
// curio/vision/feature_visual_system.hpp: the common body of the feature-based visual-system
// plug-ins: a frozen FeatureExtractor plus one small MLP per attribute concept.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <curio/eigen.hpp>

#include <curio/nn/attribute_heads.hpp>
#include <curio/param_table.hpp>
#include <curio/vision/features.hpp>
#include <curio/visual_system.hpp>

namespace curio::vision {

/// A VisualSystem whose per-box features come from `extractor` (computed once per dataset in
/// prepare(), cached on disk under PluginConfig::cache_dir) and whose classifiers are
/// nn::AttributeHeads. A plug-in is this class with its extractor chosen:
///
///   class ClevrFeatures final : public FeatureVisualSystem {
///    public: ClevrFeatures() : FeatureVisualSystem(make_clevr_extractor()) {}
///   };
///
/// Parameters (param_specs): hidden, weight_decay, batch_size, cache, threads, float_products,
/// zero_output_layer; a plug-in adds its own to params() in its constructor.
class FeatureVisualSystem : public VisualSystem {
 public:
  explicit FeatureVisualSystem(std::unique_ptr<FeatureExtractor> extractor);

  std::vector<ParamSpec> param_specs() const override;
  /// Builds the heads for `schema` and initialises them from config.seed.
  void configure(const PluginConfig& config, const AttributeSchema& schema) override;
  /// Loads or computes the features of every box of `dataset` (shared with every other
  /// instance in this process that prepares the same dataset).
  void prepare(const DatasetRef& dataset) override;
  void reset(uint64_t seed) override;
  /// Writes K rows of probabilities; throws curio::Error for an image of an unprepared
  /// dataset or whose boxes differ from the prepared ones.
  void predict(const ImageRef& image, VisualGraph& out) override;
  void train(const TrainingRequest& request) override;
  /// "curio-vision-state 1", the extractor's name, version and dimension, then the heads.
  std::string save_state() const override;
  /// Throws curio::Error when the bytes come from another extractor, version or schema.
  void load_state(const std::string& bytes) override;

  const FeatureExtractor& extractor() const { return *extractor_; }
  /// The prepared features of `dataset_id`, or null.
  std::shared_ptr<const DatasetFeatures> features(const std::string& dataset_id) const;

 protected:
  /// For a plug-in whose extractor depends on its parameters (a learned network's file):
  /// its configure() calls this with the extractor, then FeatureVisualSystem::configure().
  void set_extractor(std::unique_ptr<FeatureExtractor> extractor);
  /// The parameter table, for a plug-in's own parameters (declared after the common ones);
  /// FeatureVisualSystem::configure() sets every member the table names.
  ParamTable& params() { return params_; }

 private:
  void declare_params();
  const DatasetFeatures& prepared(const ImageRef& image) const;

  std::unique_ptr<FeatureExtractor> extractor_;
  AttributeSchema schema_;
  nn::AttributeHeads heads_;
  /// The plug-in's defaults: minibatches of 32 and single-precision products (the sweeps
  /// named in the param docs chose them on validation data).
  static nn::HeadsOptions default_heads_options();
  nn::HeadsOptions heads_options_ = default_heads_options();
  FeatureOptions options_;
  ParamTable params_;  // points into heads_options_ and options_
  std::string plugin_name_;
  bool configured_ = false;
  std::map<std::string, std::shared_ptr<const DatasetFeatures>> datasets_;
  // Per-call scratch, reused so that predict() does not allocate once warmed up.
  Eigen::MatrixXd rows_;
  std::vector<Eigen::MatrixXd> probs_;
  std::vector<std::vector<int>> labels_;
};

}  // namespace curio::vision
