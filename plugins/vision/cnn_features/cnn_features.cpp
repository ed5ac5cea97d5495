// SPDX-License-Identifier: MIT
// The cnn_features visual system: generic features from a small convolutional network
// trained offline on unlabelled crops (scripts/vision/train_generic_cnn.py, shipped as ONNX
// in experiments/models/) with one small MLP per attribute concept, as the paper pairs
// frozen VGG16 features with per-concept MLPs (docs/vision.md).
#include <curio/plugin.hpp>
#include <curio/vision/cnn_extractor.hpp>
#include <curio/vision/feature_visual_system.hpp>

namespace {

/// Stands in until configure() names the network: constructing must not read files.
class Unconfigured final : public curio::vision::FeatureExtractor {
 public:
  std::string name() const override { return "cnn"; }
  std::string version() const override { return "unconfigured"; }
  int dimension() const override { return 1; }
  std::vector<std::string> feature_names() const override { return {"none"}; }
  curio::vision::FeatureMatrix extract(const curio::vision::PixelImage&,
                                       const std::vector<curio::Box>&) const override {
    throw curio::Error("cnn_features: used before configure()");
  }
};

class CnnFeatures final : public curio::vision::FeatureVisualSystem {
 public:
  CnnFeatures() : FeatureVisualSystem(std::make_unique<Unconfigured>()) {
    params()
        .path("model", &model_, "the network's ONNX file (relative to the experiment file)",
              /*required=*/true)
        .integer("input_size", &input_size_,
                 "side of the square box crop the network reads, in pixels", 8, 256);
  }

  // The extractor depends on the params: they are read first, then the common body's.
  void configure(const curio::PluginConfig& config, const curio::AttributeSchema& schema) override {
    params().configure(config);
    try {
      set_extractor(curio::vision::make_cnn_extractor(model_, input_size_));
    } catch (const curio::ConfigError& e) {
      throw config.error("model", e.what());
    }
    FeatureVisualSystem::configure(config, schema);
  }

 private:
  std::string model_;
  int input_size_ = 32;
};

}  // namespace

CURIO_REGISTER_VISUAL_SYSTEM(CnnFeatures, "cnn_features", "1.0.0",
                             "generic features of a small CNN trained offline on unlabelled "
                             "crops (ONNX, OpenCV dnn) + one MLP per concept")
