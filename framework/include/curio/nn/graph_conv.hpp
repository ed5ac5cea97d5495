// SPDX-License-Identifier: MIT
// curio/nn/graph_conv.hpp: graph convolution z_i' = act(sum_j alpha_ij W z_j) with a spatial
// affinity alpha_ij = exp(-d_ij / d_max) over box centres (the paper's policy network).
#pragma once

#include <string>

#include <curio/nn/activations.hpp>
#include <curio/nn/linear.hpp>

namespace curio::nn {

/// Affinity of K objects from their box centres (K x 2, any unit): alpha_ij = exp(-d_ij/d_max)
/// with d_ij the Euclidean centre distance and d_max the largest pairwise distance, so
/// alpha_ii = 1 and the farthest pair gets exp(-1). When d_max = 0 (K = 1, or all centres
/// equal) every d_ij is 0 too and alpha is all ones. With `row_normalize`, each row is divided
/// by its sum (a Kipf-style mean over neighbours; off by default, as in the paper's formula).
/// `alpha` is resized to K x K only when its shape differs.
void spatial_affinity(const ConstRef& centres, Matrix& alpha, bool row_normalize = false);

/// Cache of one GraphConv forward pass (reuse per call site / time step).
struct GraphConvCache {
  Matrix mixed;   ///< K x (G*in): alpha z
  Matrix out;     ///< K x (G*out): the layer output, after the activation
  Matrix dpre;    ///< backward scratch: dL/d(pre-activation)
  Matrix dmixed;  ///< backward scratch: dL/d(mixed)
};

/// One graph-convolution layer over K nodes (rows). With groups = G, each row holds G feature
/// blocks of `in` values and the SAME W (out x in) applies to each block, so that e.g. the
/// paper's K x 64 LSTM output, read as K x 4 concepts x 16, is convolved per concept without a
/// reshape: z: K x (G*in) -> K x (G*out). No bias (the paper's formula has none).
class GraphConv {
 public:
  GraphConv() = default;
  /// Parameter "<name>.weight" (out x in).
  GraphConv(const std::string& name, int in_features, int out_features,
            Activation activation = Activation::kRelu, int groups = 1);

  /// He init for ReLU, Xavier otherwise.
  void init(Rng& rng);

  int in_features() const { return static_cast<int>(weight_.value.cols()); }
  int out_features() const { return static_cast<int>(weight_.value.rows()); }
  int groups() const { return groups_; }
  Activation activation() const { return activation_; }

  /// alpha: K x K, z: K x (G*in). The output is cache.out.
  void forward(const ConstRef& alpha, const ConstRef& z, GraphConvCache& cache) const;

  /// dout = dL/d(cache.out). Accumulates dL/dW; writes dL/dz into *dz and dL/dalpha into
  /// *dalpha unless null.
  void backward(const ConstRef& alpha, const ConstRef& z, GraphConvCache& cache,
                const ConstRef& dout, Matrix* dz, Matrix* dalpha = nullptr);

  void collect(ParameterSet& set) { set.add(weight_); }
  Parameter& weight() { return weight_; }

 private:
  Parameter weight_;
  Activation activation_ = Activation::kRelu;
  int groups_ = 1;
};

/// Re-reads a K x (G*d) matrix as (K*G) x d, row k*G + g = block g of row k (e.g. to run a
/// per-slot MLP over the K x 4 target slots), and back. `out` is resized only when needed.
void blocks_to_rows(const ConstRef& in, int groups, Matrix& out);
void rows_to_blocks(const ConstRef& in, int groups, Matrix& out);

}  // namespace curio::nn
