// SPDX-License-Identifier: MIT
// vision/feature_visual_system.cpp: frozen features + attribute heads as a VisualSystem.
#include <curio/vision/feature_visual_system.hpp>

#include <locale>
#include <sstream>

#include <curio/errors.hpp>

namespace curio::vision {
namespace {

constexpr char kStateMagic[] = "curio-vision-state 1\n";

}  // namespace

FeatureVisualSystem::FeatureVisualSystem(std::unique_ptr<FeatureExtractor> extractor)
    : extractor_(std::move(extractor)) {
  if (!extractor_) throw Error("FeatureVisualSystem: no feature extractor");
  declare_params();
}

void FeatureVisualSystem::set_extractor(std::unique_ptr<FeatureExtractor> extractor) {
  if (!extractor) throw Error("FeatureVisualSystem: no feature extractor");
  extractor_ = std::move(extractor);
  datasets_.clear();
}

nn::HeadsOptions FeatureVisualSystem::default_heads_options() {
  nn::HeadsOptions o;
  o.batch_size = 32;
  o.float_products = true;
  return o;
}

std::vector<ParamSpec> FeatureVisualSystem::param_specs() const { return params_.specs(); }

void FeatureVisualSystem::declare_params() {
  params_
      .integer("hidden", &heads_options_.hidden,
               "hidden units of each concept's MLP (features -> hidden -> states)", 1, 4096)
      .number("weight_decay", &heads_options_.weight_decay, "L2 penalty on the heads' parameters",
              0)
      .integer("batch_size", &heads_options_.batch_size,
               "rows per gradient step (drawn without replacement); 0: all labelled rows "
               "(experiments/sweeps/vision_batch_size_val.yaml)",
               0)
      .boolean("cache", &options_.use_cache,
               "keep the features of each dataset on disk under the cache directory")
      .integer("threads", &options_.threads,
               "feature-extraction threads in prepare(); 0: all cores", 0)
      .boolean("float_products", &heads_options_.float_products,
               "single-precision products in training (about 2x faster; the features are float "
               "already)")
      .boolean("zero_output_layer", &heads_options_.zero_output_layer,
               "start every head's output layer at zero (uniform beliefs until it has learned); "
               "false keeps the MLP's random init "
               "(experiments/sweeps/vision_zero_init_wide_val.yaml)");
}

void FeatureVisualSystem::configure(const PluginConfig& config, const AttributeSchema& schema) {
  params_.configure(config);
  schema_ = schema;
  std::vector<int> states;
  for (const Concept& c : schema.concepts) {
    if (c.size() < 2)
      throw ConfigError("vision '" + config.plugin_name + "': concept '" + c.name +
                        "' has fewer than 2 states");
    states.push_back(c.size());
  }
  heads_ = nn::AttributeHeads(extractor_->dimension(), states, heads_options_);
  heads_.reset(config.seed);

  plugin_name_ = config.plugin_name;
  options_.cache_dir = config.cache_dir;
  const Logger logger = config.logger;
  options_.log = [logger](int level, const std::string& m) { logger.log(level, m); };
  configured_ = true;
}

void FeatureVisualSystem::prepare(const DatasetRef& dataset) {
  if (!configured_) throw Error("vision: prepare() before configure()");
  datasets_[dataset.id] = dataset_features(*extractor_, dataset, options_);
}

void FeatureVisualSystem::reset(uint64_t seed) { heads_.reset(seed); }

std::shared_ptr<const DatasetFeatures> FeatureVisualSystem::features(
    const std::string& dataset_id) const {
  auto it = datasets_.find(dataset_id);
  return it == datasets_.end() ? nullptr : it->second;
}

const DatasetFeatures& FeatureVisualSystem::prepared(const ImageRef& image) const {
  auto it = datasets_.find(image.dataset_id);
  if (it == datasets_.end())
    throw Error("vision '" + plugin_name_ + "': dataset '" + image.dataset_id +
                "' was not prepared");
  const DatasetFeatures& f = *it->second;
  if (image.index < 0 || image.index >= f.num_images())
    throw Error("vision '" + plugin_name_ + "': image index " + std::to_string(image.index) +
                " is outside dataset '" + image.dataset_id + "' (" +
                std::to_string(f.num_images()) + " images)");
  if (f.num_boxes(image.index) != static_cast<int>(image.boxes.size()))
    throw Error("vision '" + plugin_name_ + "': image " + std::to_string(image.index) + " of '" +
                image.dataset_id + "' has " + std::to_string(image.boxes.size()) + " boxes, but " +
                std::to_string(f.num_boxes(image.index)) + " were prepared");
  return f;
}

void FeatureVisualSystem::predict(const ImageRef& image, VisualGraph& out) {
  const DatasetFeatures& f = prepared(image);
  const int k = static_cast<int>(image.boxes.size());
  out.resize(schema_, k);
  if (k == 0) return;
  rows_ = f.rows.middleRows(f.row_offset[image.index], k).cast<double>();
  heads_.predict(rows_, probs_);
  for (int a = 0; a < schema_.num_concepts(); ++a) out.concept_matrix(a) = probs_[a];
}

void FeatureVisualSystem::train(const TrainingRequest& request) {
  const int n = static_cast<int>(request.examples.size());
  const int concepts = schema_.num_concepts();
  if (static_cast<int>(request.concept_active.size()) != concepts)
    throw Error("vision '" + plugin_name_ + "': concept_active has " +
                std::to_string(request.concept_active.size()) + " entries, schema has " +
                std::to_string(concepts) + " concepts");
  if (n == 0) return;
  rows_.resize(n, extractor_->dimension());
  labels_.resize(concepts);
  for (auto& l : labels_) l.assign(n, -1);
  for (int r = 0; r < n; ++r) {
    const TrainingExample& ex = request.examples[r];
    if (!ex.image) throw Error("vision '" + plugin_name_ + "': training example without image");
    const DatasetFeatures& f = prepared(*ex.image);
    if (ex.object < 0 || ex.object >= f.num_boxes(ex.image->index))
      throw Error("vision '" + plugin_name_ + "': training example object " +
                  std::to_string(ex.object) + " is not a box of image " +
                  std::to_string(ex.image->index));
    if (static_cast<int>(ex.labels.size()) != concepts)
      throw Error("vision '" + plugin_name_ + "': training example has " +
                  std::to_string(ex.labels.size()) + " labels, schema has " +
                  std::to_string(concepts) + " concepts");
    rows_.row(r) = f.row(ex.image->index, ex.object).cast<double>();
    for (int a = 0; a < concepts; ++a) {
      const int l = ex.labels[a];
      if (l >= schema_.concepts[a].size())
        throw Error("vision '" + plugin_name_ + "': label " + std::to_string(l) +
                    " is not a state of concept '" + schema_.concepts[a].name + "'");
      labels_[a][r] = l < 0 ? -1 : l;
    }
  }
  heads_.train(rows_, labels_, request.concept_active, request.steps, request.learning_rate);
}

std::string FeatureVisualSystem::save_state() const {
  std::ostringstream header;
  header.imbue(std::locale::classic());  // a plug-in's locale would group "1.024"
  header << kStateMagic << extractor_->name() << "\n"
         << extractor_->version() << "\n"
         << extractor_->dimension() << "\n";
  return header.str() + heads_.save();
}

void FeatureVisualSystem::load_state(const std::string& bytes) {
  const std::string magic = kStateMagic;
  if (bytes.compare(0, magic.size(), magic) != 0)
    throw Error("vision '" + plugin_name_ + "': not a feature visual-system state");
  size_t pos = magic.size();
  auto line = [&]() {
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) throw Error("vision state: truncated header");
    std::string s = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    return s;
  };
  const std::string name = line(), version = line(), dim = line();
  if (name != extractor_->name() || version != extractor_->version() ||
      dim != std::to_string(extractor_->dimension()))
    throw Error("vision '" + plugin_name_ + "': the state was trained on features '" + name +
                "' version " + version + " (" + dim + " dims), this is '" + extractor_->name() +
                "' version " + extractor_->version());
  nn::AttributeHeads loaded;
  loaded.load(bytes.substr(pos));
  if (loaded.feature_dim() != extractor_->dimension() ||
      loaded.num_concepts() != schema_.num_concepts())
    throw Error("vision '" + plugin_name_ + "': the state's heads do not fit this schema");
  for (int a = 0; a < schema_.num_concepts(); ++a)
    if (loaded.num_states(a) != schema_.concepts[a].size())
      throw Error("vision '" + plugin_name_ + "': the state's concept " + std::to_string(a) +
                  " has " + std::to_string(loaded.num_states(a)) + " states, schema '" +
                  schema_.name + "' has " + std::to_string(schema_.concepts[a].size()));
  heads_ = std::move(loaded);
}

}  // namespace curio::vision
