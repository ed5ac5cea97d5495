// SPDX-License-Identifier: MIT
// A visual system that sees nothing: every prediction is uniform, so bottom-up f_v never
// fires and the graph memory is filled by questions alone. This is the "no visual system"
// regime (docs/semantics.md, Policies), and a control for experiments on vision's share.
#include <curio/plugin.hpp>

namespace {

class BlindVision final : public curio::VisualSystem {
 public:
  void configure(const curio::PluginConfig&, const curio::AttributeSchema& schema) override {
    schema_ = schema;
  }
  void prepare(const curio::DatasetRef&) override {}
  void reset(uint64_t) override {}
  void predict(const curio::ImageRef& image, curio::VisualGraph& out) override {
    out.resize(schema_, static_cast<int>(image.boxes.size()));  // resize() sets uniform
  }
  // Nothing to learn: a blind system has no features to train a classifier on.
  void train(const curio::TrainingRequest&) override {}

 private:
  curio::AttributeSchema schema_;
};

}  // namespace

CURIO_REGISTER_VISUAL_SYSTEM(BlindVision, "blind", "1.0.0",
                             "predicts uniform distributions: questions alone fill the memory")
