// SPDX-License-Identifier: MIT
// Per-concept 2-layer MLP classifiers with their own Adam optimisers.
#include <curio/nn/attribute_heads.hpp>

#include <numeric>

#include <curio/errors.hpp>
#include <curio/nn/serialize.hpp>
#include <curio/nn/softmax.hpp>

namespace curio::nn {
namespace {

constexpr char kKind[] = "attribute_heads";
constexpr uint64_t kBatchStream = 0xBA7C4ull;  // the sampler's stream, apart from the init's

}  // namespace

AttributeHeads::AttributeHeads(int feature_dim, std::vector<int> states_per_concept,
                               HeadsOptions options)
    : feature_dim_(feature_dim), states_(std::move(states_per_concept)), options_(options) {
  if (feature_dim_ < 1) throw Error("nn::AttributeHeads: feature_dim must be >= 1");
  if (options_.hidden < 1) throw Error("nn::AttributeHeads: hidden must be >= 1");
  if (options_.batch_size < 0) throw Error("nn::AttributeHeads: batch_size must be >= 0");
  for (size_t c = 0; c < states_.size(); ++c)
    if (states_[c] < 2)
      throw Error("nn::AttributeHeads: concept " + std::to_string(c) + " has " +
                  std::to_string(states_[c]) + " states, needs at least 2");
  build();
}

void AttributeHeads::build() {
  heads_.clear();
  adam_.clear();
  AdamOptions adam_options;
  adam_options.weight_decay = options_.weight_decay;
  for (size_t c = 0; c < states_.size(); ++c) {
    heads_.emplace_back("heads." + std::to_string(c),
                        std::vector<int>{feature_dim_, options_.hidden, states_[c]});
    adam_.emplace_back(adam_options);
  }
}

void AttributeHeads::reset(uint64_t seed) {
  Rng rng(seed);
  for (Mlp& head : heads_) {
    head.init(rng);
    // The output layer starts at zero, so an untrained head says "uniform" for every box.
    // With Xavier init a fresh head already puts 0.9+ on a random state for some boxes (its
    // logits scale with the feature norm), and f_v would write those guesses into memory
    // before the head has seen a label; wrong beliefs then spoil the questions that use
    // them and, through wrong answers, the next labels.
    if (options_.zero_output_layer) head.layer(head.num_layers() - 1).weight().value.setZero();
  }
  for (Adam& adam : adam_) adam.reset();
  batch_rng_ = Rng(seed).derive(kBatchStream);
}

ParameterSet AttributeHeads::parameters(int concept_index) {
  ParameterSet set;
  heads_.at(static_cast<size_t>(concept_index)).collect(set);
  return set;
}

void AttributeHeads::predict(const Eigen::MatrixXd& features,
                             std::vector<Eigen::MatrixXd>& out) const {
  if (features.cols() != feature_dim_)
    throw Error("nn::AttributeHeads::predict: features have " + std::to_string(features.cols()) +
                " columns, expected " + std::to_string(feature_dim_));
  out.resize(states_.size());
  if (options_.float_products) {
    // The same network with its one large product in float, as in training: measuring the
    // visual system on the held-out folds (every 5 images) is a third of an evaluation fold.
    // Scratch is local, so that concurrent predict() calls are safe.
    const Eigen::MatrixXf xf = features.cast<float>();
    Eigen::MatrixXf w0f, hf;
    Matrix hidden, logits;
    for (size_t c = 0; c < heads_.size(); ++c) {
      const Linear& l0 = heads_[c].layer(0);
      w0f = l0.weight().value.cast<float>();
      hf.noalias() = xf * w0f.transpose();
      hidden = hf.cast<double>();
      hidden.rowwise() += l0.bias().value.row(0);
      apply_activation(Activation::kRelu, hidden);
      heads_[c].layer(1).forward(hidden, logits);
      softmax_rows(logits, out[c]);
    }
    return;
  }
  MlpCache cache;  // local, so that concurrent predict() calls are safe
  for (size_t c = 0; c < heads_.size(); ++c) {
    heads_[c].forward(features, cache);
    softmax_rows(cache.out, out[c]);
  }
}

void AttributeHeads::gather_rows(const Eigen::MatrixXd& features, const std::vector<int>& labels,
                                 Matrix& x, std::vector<int>& y) const {
  if (static_cast<Eigen::Index>(labels.size()) != features.rows())
    throw Error("nn::AttributeHeads: " + std::to_string(labels.size()) + " labels for " +
                std::to_string(features.rows()) + " feature rows");
  int n = 0;
  for (int label : labels) n += label >= 0 ? 1 : 0;
  x.resize(n, features.cols());
  y.clear();
  y.reserve(static_cast<size_t>(n));
  for (Eigen::Index r = 0; r < features.rows(); ++r) {
    const int label = labels[static_cast<size_t>(r)];
    if (label < 0) continue;
    x.row(static_cast<Eigen::Index>(y.size())) = features.row(r);
    y.push_back(label);
  }
}

double AttributeHeads::head_gradient(int c, const ConstRef& x, const std::vector<int>& y) {
  Mlp& head = heads_[static_cast<size_t>(c)];
  ParameterSet set;
  head.collect(set);
  set.zero_grad();
  if (y.empty()) return 0.0;
  head.forward(x, cache_);
  const double loss = cross_entropy_rows(cache_.out, y, probs_, &dlogits_);
  // Features are frozen: no input gradient (it would be the largest product of the step).
  head.backward(x, cache_, dlogits_, nullptr);
  return loss;
}

double AttributeHeads::head_gradient_float(int c, const Eigen::MatrixXf& xt,
                                           const std::vector<int>& y) {
  Mlp& head = heads_[static_cast<size_t>(c)];
  ParameterSet set;
  head.collect(set);
  set.zero_grad();
  if (y.empty()) return 0.0;
  // The same network as Mlp::forward/backward, written out so that only the two
  // N x feature_dim x hidden products run in float; everything small stays double.
  Linear& l0 = head.layer(0);
  Linear& l1 = head.layer(1);
  w0f_ = l0.weight().value.cast<float>();
  hf_.resize(xt.cols(), w0f_.rows());
  hf_.noalias() = xt.transpose() * w0f_.transpose();
  hidden_ = hf_.cast<double>();
  hidden_.rowwise() += l0.bias().value.row(0);
  apply_activation(Activation::kRelu, hidden_);
  l1.forward(hidden_, logits_);
  const double loss = cross_entropy_rows(logits_, y, probs_, &dlogits_);
  l1.backward(hidden_, dlogits_, &dhidden_);
  activation_backward(Activation::kRelu, hidden_, dhidden_);
  l0.bias().grad.row(0) += dhidden_.colwise().sum();
  dhf_ = dhidden_.cast<float>();
  dw0f_.resize(dhf_.cols(), xt.rows());
  dw0f_.noalias() = dhf_.transpose() * xt.transpose();
  l0.weight().grad += dw0f_.cast<double>();
  return loss;
}

double AttributeHeads::loss_and_gradient(const Eigen::MatrixXd& features,
                                         const std::vector<int>& labels, int concept_index) {
  if (concept_index < 0 || concept_index >= num_concepts())
    throw Error("nn::AttributeHeads: concept index " + std::to_string(concept_index) +
                " out of range");
  Matrix x;
  std::vector<int> y;
  gather_rows(features, labels, x, y);
  if (options_.float_products) {
    xft_ = x.transpose().cast<float>();
    return head_gradient_float(concept_index, xft_, y);
  }
  return head_gradient(concept_index, x, y);
}

void AttributeHeads::train(const Eigen::MatrixXd& features,
                           const std::vector<std::vector<int>>& labels,
                           const std::vector<bool>& active, int steps, double learning_rate) {
  const size_t n_concepts = states_.size();
  if (features.cols() != feature_dim_)
    throw Error("nn::AttributeHeads::train: features have " + std::to_string(features.cols()) +
                " columns, expected " + std::to_string(feature_dim_));
  if (labels.size() != n_concepts || active.size() != n_concepts)
    throw Error("nn::AttributeHeads::train: expected labels and active flags for " +
                std::to_string(n_concepts) + " concepts, got " + std::to_string(labels.size()) +
                " and " + std::to_string(active.size()));
  Matrix x;
  std::vector<int> y;
  std::vector<int> order;
  for (size_t c = 0; c < n_concepts; ++c) {
    if (!active[c]) continue;
    for (int label : labels[c])
      if (label >= states_[c])
        throw Error("nn::AttributeHeads::train: label " + std::to_string(label) +
                    " out of range for concept " + std::to_string(c) + " with " +
                    std::to_string(states_[c]) + " states");
    // The labelled rows are fixed for the whole call: gather them once, not per step.
    gather_rows(features, labels[c], x, y);
    const int n = static_cast<int>(y.size());
    if (n == 0) continue;
    const ParameterSet set = parameters(static_cast<int>(c));
    const bool use_float = options_.float_products;
    if (use_float) xft_ = x.transpose().cast<float>();  // once per call: the rows are fixed
    const int batch = options_.batch_size > 0 && options_.batch_size < n ? options_.batch_size : n;
    if (batch < n) {
      order.resize(static_cast<size_t>(n));
      if (use_float) {
        batch_xft_.resize(feature_dim_, batch);
      } else {
        batch_x_.resize(batch, feature_dim_);
      }
      batch_y_.resize(static_cast<size_t>(batch));
    }
    for (int s = 0; s < steps; ++s) {
      if (batch < n) {
        // Partial Fisher-Yates over a fresh identity: `batch` distinct rows, seeded order.
        std::iota(order.begin(), order.end(), 0);
        for (int i = 0; i < batch; ++i) {
          const int j = i + batch_rng_.below(n - i);
          std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
          const int row = order[static_cast<size_t>(i)];
          if (use_float) {
            batch_xft_.col(i) = xft_.col(row);
          } else {
            batch_x_.row(i) = x.row(row);
          }
          batch_y_[static_cast<size_t>(i)] = y[static_cast<size_t>(row)];
        }
        if (use_float) {
          head_gradient_float(static_cast<int>(c), batch_xft_, batch_y_);
        } else {
          head_gradient(static_cast<int>(c), batch_x_, batch_y_);
        }
      } else if (use_float) {
        head_gradient_float(static_cast<int>(c), xft_, y);
      } else {
        head_gradient(static_cast<int>(c), x, y);
      }
      adam_[c].step(set, learning_rate);
    }
  }
}

std::string AttributeHeads::save() const {
  ByteWriter w(kKind);
  w.u32(static_cast<uint32_t>(feature_dim_));
  w.u32(static_cast<uint32_t>(states_.size()));
  for (int n : states_) w.u32(static_cast<uint32_t>(n));
  w.u32(static_cast<uint32_t>(options_.hidden));
  w.f64(options_.weight_decay);
  w.u32(static_cast<uint32_t>(options_.batch_size));
  w.u8(options_.float_products ? 1 : 0);
  write_rng(w, batch_rng_);
  for (size_t c = 0; c < heads_.size(); ++c) {
    // collect() needs non-const access to hand out pointers; writing only reads through them.
    write_parameters(w, const_cast<AttributeHeads*>(this)->parameters(static_cast<int>(c)));
    write_adam(w, adam_[c]);
  }
  return w.finish();
}

void AttributeHeads::load(const std::string& bytes) {
  ByteReader r(bytes, kKind, "attribute heads");
  const int feature_dim = static_cast<int>(r.u32());
  const uint32_t n_concepts = r.u32();
  if (n_concepts > 4096) r.fail("implausible concept count " + std::to_string(n_concepts));
  std::vector<int> states;
  for (uint32_t c = 0; c < n_concepts; ++c) states.push_back(static_cast<int>(r.u32()));
  HeadsOptions options;
  options.hidden = static_cast<int>(r.u32());
  options.weight_decay = r.f64();
  options.batch_size = static_cast<int>(r.u32());
  options.float_products = r.u8() != 0;
  // A valid checksum does not make a hand-made blob sensible: refuse absurd sizes before
  // allocating them.
  constexpr int kMaxSize = 1 << 20;
  if (feature_dim > kMaxSize || options.hidden > kMaxSize || options.batch_size > kMaxSize)
    r.fail("implausible sizes (feature_dim " + std::to_string(feature_dim) + ", hidden " +
           std::to_string(options.hidden) + ")");
  for (int n : states)
    if (n > kMaxSize) r.fail("implausible state count " + std::to_string(n));
  // Build into a temporary so that a failure leaves *this untouched.
  AttributeHeads loaded;
  try {
    loaded = AttributeHeads(feature_dim, states, options);
  } catch (const Error& e) {
    r.fail(std::string("inconsistent shapes: ") + e.what());
  }
  read_rng(r, loaded.batch_rng_);
  for (uint32_t c = 0; c < n_concepts; ++c) {
    read_parameters(r, loaded.parameters(static_cast<int>(c)));
    read_adam(r, loaded.adam_[c]);
  }
  r.expect_end();
  *this = std::move(loaded);
}

}  // namespace curio::nn
