// SPDX-License-Identifier: MIT
// The paper's own question-policy network (appendix "Question Generator"), as written there,
// for `architecture: paper`. It is built for a fixed number of concepts C (the paper's 4).
//
// Shapes (K objects, S = hidden / 4 units per concept, so the LSTM state is K x (C S)):
//   loc      MLP 4-4-2 (ReLU) on the normalised boxes -> K x 2
//   x_t      K x (C * 8): per object the 8 channels of each of its C slots, concept-major
//   h_t      K x (C S)       LSTM(x_t, h_{t-1}, c_{t-1}); at C = 4, S = 16: K x 32 -> K x 64
//   target:  h_t read as K x C x S ((K C) x S nodes), conv S->16, conv 16->16, each over the
//            objects of one concept with the SAME W -> MLP 16-16-1 per node -> softmax over
//            the K C slots; value: mean over the K C nodes -> MLP 16-16-1
//   refs:    rows j != k*: [h_{k*}, h_j] -> (K-1) x 2 C S (128 at C = 4) -> conv 64 -> conv 64
//            -> MLP 64-32-1 -> softmax over K-1; value: mean of the rows -> MLP 64-32-1
//   use:     its own conv 64 -> conv 64 on the same rows -> mean -> MLP 64-32-1 -> sigmoid
// Every conv is z'_i = relu(sum_j alpha_ij W z_j), no bias and no normalisation, with
// alpha_ij = exp(-d_ij / d_max) over box centres (alpha_ii = 1); on the reference rows alpha
// is restricted to the K-1 candidates. With NetConfig::spatial_inputs the slots carry the two
// spatial channels and each reference row the "target is the closest in its relation" flag
// (curio's additions; the paper has neither). With NetConfig::self_weight every conv also
// adds W_s z_i (the smallest change against over-smoothing; off: the paper exactly).
// docs/learned_policy.md compares both networks.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>
#include <curio/nn/graph_conv.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

#include "policy_net.hpp"

namespace curio::learned {

namespace detail {

/// The paper's graph convolution z' = relu(sum_j alpha_ij W z_j), optionally plus W_s z_i.
/// The self term is a second graph convolution over the identity, so that it acts per
/// concept group exactly like the neighbour term.
class PaperConv {
 public:
  struct Cache {
    nn::GraphConvCache nb, self;
    Matrix out, dpre, dz_self;
  };
  PaperConv(const std::string& name, int in, int out, int groups, bool self_weight)
      : nb_(name, in, out, nn::Activation::kNone, groups),
        self_(name + ".self", in, out, nn::Activation::kNone, groups),
        has_self_(self_weight) {}
  void init(Rng& rng) {
    nb_.init(rng);
    if (has_self_) self_.init(rng);
  }
  void collect(nn::ParameterSet& set) {
    nb_.collect(set);
    if (has_self_) self_.collect(set);
  }
  /// `identity`: the K x K identity of the same graph (used only with the self term).
  void forward(const nn::ConstRef& alpha, const nn::ConstRef& identity, const nn::ConstRef& z,
               Cache& c) const {
    nb_.forward(alpha, z, c.nb);
    c.out = c.nb.out;
    if (has_self_) {
      self_.forward(identity, z, c.self);
      c.out += c.self.out;
    }
    nn::apply_activation(nn::Activation::kRelu, c.out);
  }
  /// dout: dL/d(out). Writes dL/dz into *dz.
  void backward(const nn::ConstRef& alpha, const nn::ConstRef& identity, const nn::ConstRef& z,
                Cache& c, const nn::ConstRef& dout, Matrix* dz) {
    c.dpre = dout;
    nn::activation_backward(nn::Activation::kRelu, c.out, c.dpre);
    nb_.backward(alpha, z, c.nb, c.dpre, dz);
    if (has_self_) {
      self_.backward(identity, z, c.self, c.dpre, &c.dz_self);
      *dz += c.dz_self;
    }
  }

 private:
  nn::GraphConv nb_, self_;
  bool has_self_ = false;
};

}  // namespace detail

/// Everything round t computed, kept for the backward pass.
struct PaperRound : RoundOutputs {
  Matrix x;  ///< LSTM input, K x (C * channels)
  nn::LstmStep lstm;
  // Target branch.
  detail::PaperConv::Cache t1, t2;
  Matrix t_rows, t_pool;  ///< t2's output as (K C) x 16 nodes, and their mean
  nn::MlpCache t_head, t_value;
  // Reference and use branches (only when K > 1).
  Matrix xref, alpha_ref, r_pool, u_pool;
  detail::PaperConv::Cache r1, r2, s1, s2;
  nn::MlpCache r_head, r_value, s_head;
};

/// The paper's policy network (see the file comment).
class PaperNet final : public PolicyNetwork {
 public:
  /// The sizes `config.concepts` fixes (an image with another number is refused).
  static int lstm_input(const NetConfig& c) { return c.concepts * c.channels(); }
  static int state_width(const NetConfig& c) { return c.concepts * c.slot_width(); }
  static int reference_input(const NetConfig& c) {
    return 2 * state_width(c) + (c.spatial_inputs ? 1 : 0);
  }

  explicit PaperNet(const NetConfig& config)
      : PolicyNetwork(config),
        location_("loc", {4, 4, 2}),
        lstm_("lstm", lstm_input(config), state_width(config)),
        t1_("target.conv1", config.slot_width(), config.target_width, config.concepts,
            config.self_weight),
        t2_("target.conv2", config.target_width, config.target_width, config.concepts,
            config.self_weight),
        t_head_("target.head", {config.target_width, config.target_width, 1}),
        t_value_("target.value", {config.target_width, config.target_width, 1}),
        r1_("reference.conv1", reference_input(config), config.reference_width, 1,
            config.self_weight),
        r2_("reference.conv2", config.reference_width, config.reference_width, 1,
            config.self_weight),
        r_head_("reference.head", {config.reference_width, config.reference_width / 2, 1}),
        r_value_("reference.value", {config.reference_width, config.reference_width / 2, 1}),
        s1_("use.conv1", reference_input(config), config.reference_width, 1, config.self_weight),
        s2_("use.conv2", config.reference_width, config.reference_width, 1, config.self_weight),
        s_head_("use.head", {config.reference_width, config.reference_width / 2, 1}) {
    if (config.hidden < 4 || config.hidden % 4 != 0)
      throw Error("learned policy: hidden must be a positive multiple of 4, got " +
                  std::to_string(config.hidden));
    if (config.concepts < 1) throw Error("learned policy: the paper network needs concepts >= 1");
    location_.collect(params_);
    lstm_.collect(params_);
    for (auto* g : {&t1_, &t2_}) g->collect(params_);
    for (auto* m : {&t_head_, &t_value_}) m->collect(params_);
    for (auto* g : {&r1_, &r2_}) g->collect(params_);
    for (auto* m : {&r_head_, &r_value_}) m->collect(params_);
    for (auto* g : {&s1_, &s2_}) g->collect(params_);
    s_head_.collect(params_);
  }

  void init(Rng& rng) override {
    location_.init(rng);
    lstm_.init(rng);
    for (auto* g : {&t1_, &t2_, &r1_, &r2_, &s1_, &s2_}) g->init(rng);
    for (auto* m : {&t_head_, &t_value_, &r_head_, &r_value_, &s_head_}) m->init(rng);
  }
  void zero_value_outputs() override { zero_last_layers({&t_value_, &r_value_}); }
  void zero_policy_outputs() override { zero_last_layers({&t_head_, &r_head_, &s_head_}); }

  void begin_image(const nn::ConstRef& boxes, const nn::ConstRef& centres, int num_concepts,
                   bool record, int max_rounds, const SpatialFacts* facts = nullptr) override {
    if (num_concepts != config_.concepts)
      throw Error(
          "learned policy: the paper network was built for " + std::to_string(config_.concepts) +
          " concepts, this schema has " + std::to_string(num_concepts) +
          "; set params.concepts: " + std::to_string(num_concepts) + " (and train it for them)");
    start_image(boxes, num_concepts, record, facts);
    boxes_ = boxes;
    rounds_cache_.start(record, max_rounds);
    nn::spatial_affinity(centres, alpha_, false);
    // The self term's graphs (objects; reference candidates), the same every round.
    identity_ = Matrix::Identity(k_, k_);
    identity_ref_ = Matrix::Identity(k_ - 1, k_ - 1);
    location_.forward(boxes_, loc_cache_);
    h0_.setZero(k_, state_width(config_));
    c0_.setZero(k_, state_width(config_));
  }

  const PaperRound& round(int t) const override { return rounds_cache_[t]; }
  PaperRound& round(int t) override { return rounds_cache_[t]; }

  PaperRound& forward_target(const RoundInput& in) override {
    PaperRound& r = rounds_cache_.open(rounds_);
    const Matrix& h_prev = rounds_ == 0 ? h0_ : rounds_cache_[rounds_ - 1].lstm.h;
    const Matrix& c_prev = rounds_ == 0 ? c0_ : rounds_cache_[rounds_ - 1].lstm.c;
    const int nch = config_.channels();
    r.x.resize(k_, c_ * nch);
    for (int k = 0; k < k_; ++k)
      for (int a = 0; a < c_; ++a)
        for (int ch = 0; ch < nch; ++ch)
          r.x(k, a * nch + ch) = slot_channel(in, loc_cache_.out, k, a, ch);
    lstm_.forward(r.x, h_prev, c_prev, r.lstm);
    t1_.forward(alpha_, identity_, r.lstm.h, r.t1);
    t2_.forward(alpha_, identity_, r.t1.out, r.t2);
    nn::blocks_to_rows(r.t2.out, c_, r.t_rows);  // row k * C + a: slot (k, a)
    t_head_.forward(r.t_rows, r.t_head);
    r.t_pool = r.t_rows.colwise().mean();
    t_value_.forward(r.t_pool, r.t_value);
    finish_target(in, r.t_head.out, r.t_value.out, r);
    return r;
  }

  PaperRound& forward_reference(int target_slot) override {
    PaperRound& r = rounds_cache_[rounds_ - 1];
    if (!start_reference(target_slot, r)) return r;
    const int w = state_width(config_);
    const int kt = target_slot / c_;
    const int n = k_ - 1;
    const Matrix& h = r.lstm.h;
    r.xref.resize(n, reference_input(config_));
    r.alpha_ref.resize(n, n);
    for (int i = 0; i < n; ++i) {
      const int j = candidate_object(i, kt);
      r.xref.block(i, 0, 1, w) = h.row(kt);
      r.xref.block(i, w, 1, w) = h.row(j);
      if (config_.spatial_inputs) r.xref(i, 2 * w) = facts_.closest(kt, j);
      for (int i2 = 0; i2 < n; ++i2) r.alpha_ref(i, i2) = alpha_(j, candidate_object(i2, kt));
    }
    r1_.forward(r.alpha_ref, identity_ref_, r.xref, r.r1);
    r2_.forward(r.alpha_ref, identity_ref_, r.r1.out, r.r2);
    r_head_.forward(r.r2.out, r.r_head);
    reference_distribution(r.r_head.out, r);
    r.r_pool = r.r2.out.colwise().mean();
    r_value_.forward(r.r_pool, r.r_value);
    r.v_reference = r.r_value.out(0, 0);
    s1_.forward(r.alpha_ref, identity_ref_, r.xref, r.s1);
    s2_.forward(r.alpha_ref, identity_ref_, r.s1.out, r.s2);
    r.u_pool = r.s2.out.colwise().mean();
    s_head_.forward(r.u_pool, r.s_head);
    r.logit_use = r.s_head.out(0, 0);
    r.p_use = nn::sigmoid(r.logit_use);
    return r;
  }

 private:
  void begin_backward() override {
    dh_.resize(rounds_);
    for (int t = 0; t < rounds_; ++t) dh_[t].setZero(k_, state_width(config_));
  }

  void backward_round(int t, const HeadGradients& g) override {
    PaperRound& r = round(t);
    const int kc = k_ * c_;
    Matrix& dh = dh_[t];
    t_head_.backward(r.t_rows, r.t_head, g.target_scores, &drows_);
    t_value_.backward(r.t_pool, r.t_value, g.target_value, &dpool_);
    drows_.rowwise() += dpool_.row(0) / static_cast<double>(kc);
    nn::rows_to_blocks(drows_, c_, dt2_);
    t2_.backward(alpha_, identity_, r.t1.out, r.t2, dt2_, &dt1_);
    t1_.backward(alpha_, identity_, r.lstm.h, r.t1, dt1_, &dtmp_);
    dh += dtmp_;
    if (!r.has_reference) return;
    const int n = k_ - 1;
    const int w = state_width(config_);
    const int kt = r.action.slot / c_;
    s_head_.backward(r.u_pool, r.s_head, g.use_logit, &dpool_);
    ds2_.resize(n, config_.reference_width);
    for (int i = 0; i < n; ++i) ds2_.row(i) = dpool_.row(0) / static_cast<double>(n);
    s2_.backward(r.alpha_ref, identity_ref_, r.s1.out, r.s2, ds2_, &ds1_);
    s1_.backward(r.alpha_ref, identity_ref_, r.xref, r.s1, ds1_, &dxref_);
    r_head_.backward(r.r2.out, r.r_head, g.reference_scores, &dr2_);
    r_value_.backward(r.r_pool, r.r_value, g.reference_value, &dpool_);
    for (int i = 0; i < n; ++i) dr2_.row(i) += dpool_.row(0) / static_cast<double>(n);
    r2_.backward(r.alpha_ref, identity_ref_, r.r1.out, r.r2, dr2_, &dr1_);
    r1_.backward(r.alpha_ref, identity_ref_, r.xref, r.r1, dr1_, &dtmp_);
    dxref_ += dtmp_;
    for (int i = 0; i < n; ++i) {
      dh.row(kt) += dxref_.block(i, 0, 1, w);
      dh.row(candidate_object(i, kt)) += dxref_.block(i, w, 1, w);
    }
  }

  void backward_through_time() override {
    const int w = state_width(config_);
    const int nch = config_.channels();
    carry_h_.setZero(k_, w);
    carry_c_.setZero(k_, w);
    dloc_.setZero(k_, 2);
    for (int t = rounds_ - 1; t >= 0; --t) {
      PaperRound& r = round(t);
      dh_total_ = dh_[t] + carry_h_;
      lstm_.backward(r.lstm, dh_total_, carry_c_, &dx_, &dh_prev_, &dc_prev_, scratch_);
      carry_c_ = dc_prev_;
      carry_h_ = dh_prev_;
      // Location channels 1-2 of every slot of the object.
      for (int k = 0; k < k_; ++k)
        for (int a = 0; a < c_; ++a) {
          dloc_(k, 0) += dx_(k, a * nch + 1);
          dloc_(k, 1) += dx_(k, a * nch + 2);
        }
    }
    location_.backward(boxes_, loc_cache_, dloc_, nullptr);
  }

  nn::Mlp location_;
  nn::LstmCell lstm_;
  detail::PaperConv t1_, t2_;
  nn::Mlp t_head_, t_value_;
  detail::PaperConv r1_, r2_;
  nn::Mlp r_head_, r_value_;
  detail::PaperConv s1_, s2_;
  nn::Mlp s_head_;

  // Per-image state.
  Matrix boxes_, alpha_, identity_, identity_ref_, h0_, c0_;
  nn::MlpCache loc_cache_;
  RoundBuffer<PaperRound> rounds_cache_;
  // Backward scratch.
  std::vector<Matrix> dh_;
  Matrix drows_, dpool_, dt2_, dt1_, dtmp_, ds2_, ds1_, dxref_, dr2_, dr1_;
  Matrix carry_h_, carry_c_, dh_total_, dx_, dh_prev_, dc_prev_, dloc_;
  nn::LstmBackwardScratch scratch_;
};

}  // namespace curio::learned
