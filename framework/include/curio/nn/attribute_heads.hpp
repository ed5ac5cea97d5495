// SPDX-License-Identifier: MIT
// curio/nn/attribute_heads.hpp: one 2-layer MLP classifier per attribute concept, trained with
// Adam on labels from the agent's memory (shared by the visual-system plug-ins).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <curio/nn/adam.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/rng.hpp>

namespace curio::nn {

struct HeadsOptions {
  int hidden = 64;            ///< hidden width of every head (feature -> hidden -> n_c)
  double weight_decay = 0.0;  ///< coupled L2 on all head parameters (Adam's weight_decay)
  int batch_size = 0;         ///< rows per Adam step; 0 = all labelled rows (full batch)
  /// Compute the two large products of a training step (features x W1^T forward, and
  /// dW1 = dH^T features) in single precision: about twice as fast, gradients within about
  /// 1e-6 relative of the double ones; predict() then computes its first-layer product in
  /// float too (probabilities within about 1e-6). Weights and Adam state stay double.
  bool float_products = false;
  /// reset() sets every head's output layer to zero, so that an untrained head predicts
  /// uniform; false keeps the layer's random init. Used by reset() only, so not saved.
  bool zero_output_layer = true;
};

/// The visual system's classifiers: for concept c, an MLP feature_dim -> hidden (ReLU) -> n_c
/// whose softmax is the belief v^c of each object. Each concept has its OWN Adam optimiser, so
/// that an inactive concept's weights and moments stay exactly as they were.
///
/// Optimiser lifetime (design decision): the moments and step counts persist across train()
/// calls and are cleared only by reset(), i.e. one optimiser per episode, as a researcher
/// training "the model" with Adam over the images of an episode would expect; the caller
/// passes the decayed learning rate (1e-4 * 0.99^i in the paper) to each train() call.
///
/// Not thread-safe for concurrent train() on one instance; predict() is const and may run
/// concurrently with other predict() calls.
class AttributeHeads {
 public:
  AttributeHeads() = default;
  /// Builds the heads (weights zero until reset()). states_per_concept[c] = n_c >= 2.
  AttributeHeads(int feature_dim, std::vector<int> states_per_concept, HeadsOptions options = {});

  // Copyable and movable: the heads own their parameters and optimisers by value.

  /// Seeded random init (He for the hidden layer; output weights and all biases zero, so an
  /// untrained head predicts uniform);
  /// clears every Adam state and re-seeds the mini-batch sampler. Call at each episode start.
  void reset(uint64_t seed);

  int num_concepts() const { return static_cast<int>(states_.size()); }
  int feature_dim() const { return feature_dim_; }
  int num_states(int concept_index) const { return states_[static_cast<size_t>(concept_index)]; }
  const HeadsOptions& options() const { return options_; }

  /// Probabilities (softmax) of every concept for N feature rows (N x feature_dim):
  /// out[c] is N x n_c, each row sums to 1.
  void predict(const Eigen::MatrixXd& features, std::vector<Eigen::MatrixXd>& out) const;

  /// `steps` Adam steps of mean cross-entropy for each active concept, over the rows whose
  /// label for that concept is >= 0 (labels[c][row], -1 = no label; labels[c].size() == N),
  /// with step size `learning_rate`. A concept with no labelled row, or inactive, is not
  /// stepped at all (its Adam step count does not advance). With batch_size > 0 each step
  /// draws that many labelled rows without replacement from the heads' own Rng.
  /// Deterministic given the reset seed and the sequence of inputs.
  void train(const Eigen::MatrixXd& features, const std::vector<std::vector<int>>& labels,
             const std::vector<bool>& active, int steps, double learning_rate);

  /// Mean cross-entropy of concept c over rows with labels[row] >= 0; REPLACES that head's
  /// gradients with dL/dparams, computed as train() does (in float products if the option is
  /// set), for tests and diagnostics. 0 with zero gradient if no row is labelled.
  double loss_and_gradient(const Eigen::MatrixXd& features, const std::vector<int>& labels,
                           int concept_index);

  /// The parameters of concept c's head: layer 0 weight, bias, layer 1 weight, bias.
  ParameterSet parameters(int concept_index);
  /// Forgets concept c's Adam moments and step count (weights kept), for a caller that wants
  /// a fresh optimiser per update instead of one per episode.
  void clear_optimizer(int concept_index) { adam_.at(static_cast<size_t>(concept_index)).reset(); }
  /// Concept c's optimiser.
  const Adam& optimizer(int concept_index) const {
    return adam_[static_cast<size_t>(concept_index)];
  }

  /// Versioned binary state: shapes, options, weights, Adam states, sampler Rng.
  std::string save() const;
  /// Replaces this object's whole state with a save() blob (its shapes and options come from
  /// the blob). Throws curio::Error on a bad magic, version, checksum or kind; all or nothing.
  void load(const std::string& bytes);

 private:
  void build();
  void gather_rows(const Eigen::MatrixXd& features, const std::vector<int>& labels, Matrix& x,
                   std::vector<int>& y) const;
  double head_gradient(int c, const ConstRef& x, const std::vector<int>& y);
  /// `xt`: the rows' features transposed (feature_dim x n, one column per row), so that a
  /// mini-batch is gathered by contiguous column copies.
  double head_gradient_float(int c, const Eigen::MatrixXf& xt, const std::vector<int>& y);

  int feature_dim_ = 0;
  std::vector<int> states_;
  HeadsOptions options_;
  std::vector<Mlp> heads_;
  std::vector<Adam> adam_;
  Rng batch_rng_;
  // Training scratch, reused across steps and calls.
  MlpCache cache_;
  Matrix probs_, dlogits_, batch_x_;
  std::vector<int> batch_y_;
  // Scratch of the float_products path.
  Eigen::MatrixXf xft_, batch_xft_, w0f_, hf_, dhf_, dw0f_;
  Matrix hidden_, logits_, dhidden_;
};

}  // namespace curio::nn
