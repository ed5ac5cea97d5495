// SPDX-License-Identifier: MIT
// curio's network for the learned policy (`architecture: curio`, the default): the paper's
// appendix "Question Generator" recast per (object, concept) slot, so that one network serves
// any |A|: an LSTM over slots, graph convolutions with a self weight and a row-normalised
// spatial affinity, a target head, a reference head, a use-reference head and value heads,
// with a written-out backward pass through the dialog of one image (BPTT). The loss and the
// gradients at the heads are a2c_loss.hpp's; paper_net.hpp is the paper's own network.
//
// Shapes (K objects, C concepts, S = hidden / 4 units per slot, KC = K * C slots):
//   x_t      KC x 8    per slot: [H(p)/log n, loc(2), tgt, ref, used_ref, tgt_valid, ref_valid]
//   u_t      KC x (16 + S)  [x_t, mean over the object's concepts of x_t, same mean of h_{t-1}]
//   h_t      KC x S    LSTM(u_t, h_{t-1}, c_{t-1}); at C = 4, K x (4 S) = the paper's K x 64
//   target:  h_t -> conv 16 -> conv 16 -> MLP 16-16-1 -> softmax over KC slots
//            value: mean of the second conv's rows -> MLP 16-16-1
//   refs:    rows j != k*: [h_{k*a*}, mean_a h_{k*a}, mean_a h_{ja}, max_a h_{ja}, alpha_{k*j}]
//            (K-1) x (4S + 1) -> conv 64 -> conv 64 -> MLP 64-32-1 -> softmax over K-1
//            use:  conv 64 -> conv 64 -> mean -> MLP 64-32-1 -> sigmoid
//            value: mean of the rows -> MLP (4S+1)-32-1
// Each conv is z'_i = relu(W_s z_i + b + sum_j abar_ij W_n z_j), abar the row-normalised
// affinity exp(-d_ij / d_max) of box centres; on the target branch it acts on slots, mixing a
// slot only with the same concept of other objects (abar kron I_C), with one W per layer for
// every concept. Every weight is shared across concepts, so one network serves any |A|.
// docs/learned_policy.md explains these choices.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>
#include <curio/nn/graph_conv.hpp>
#include <curio/nn/linear.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

#include "policy_net.hpp"

namespace curio::learned {

namespace detail {

/// One graph-convolution layer with a self weight (see the file comment).
class ContextConv {
 public:
  struct Cache {
    Matrix out, dpre, dz_nb;
    nn::GraphConvCache nb;
  };
  ContextConv() = default;
  ContextConv(const std::string& name, int in, int out)
      : self_(name + ".self", in, out), nb_(name + ".nb", in, out, nn::Activation::kNone) {}
  void init(Rng& rng) {
    self_.init(rng, nn::Init::kHe);
    nb_.init(rng);
  }
  void forward(const nn::ConstRef& alpha, const nn::ConstRef& z, Cache& c) const {
    self_.forward(z, c.out);
    nb_.forward(alpha, z, c.nb);
    c.out += c.nb.out;
    nn::apply_activation(nn::Activation::kRelu, c.out);
  }
  /// dout: dL/d(out). Writes dL/dz into *dz unless null.
  void backward(const nn::ConstRef& alpha, const nn::ConstRef& z, Cache& c,
                const nn::ConstRef& dout, Matrix* dz) {
    c.dpre = dout;
    nn::activation_backward(nn::Activation::kRelu, c.out, c.dpre);
    nb_.backward(alpha, z, c.nb, c.dpre, dz ? &c.dz_nb : nullptr);
    self_.backward(z, c.dpre, dz);
    if (dz) *dz += c.dz_nb;
  }
  void collect(nn::ParameterSet& set) {
    self_.collect(set);
    nb_.collect(set);
  }

 private:
  nn::Linear self_;
  nn::GraphConv nb_;
};

}  // namespace detail

/// Everything round t computed, kept for the backward pass.
struct CurioRound : RoundOutputs {
  nn::LstmStep lstm;
  Matrix u;  ///< LSTM input
  // Target branch.
  detail::ContextConv::Cache t1, t2;
  nn::MlpCache t_head, t_value;
  Matrix t_pool;
  // Reference branch (only when K > 1).
  Matrix hbar, hmax, alpha_ref, xref, x_pool, u_pool;
  Eigen::MatrixXi hmax_arg;  ///< K x S: concept index holding each max
  detail::ContextConv::Cache r1, r2, s1, s2;
  nn::MlpCache r_head, s_head, r_value;
};

/// curio's policy network (see the file comment).
class CurioNet final : public PolicyNetwork {
 public:
  explicit CurioNet(const NetConfig& config = NetConfig())
      : PolicyNetwork(config),
        location_("loc", {4, 4, 2}),
        lstm_("lstm", 2 * config.channels() + config.slot_width(), config.slot_width()),
        t1_("target.conv1", config.slot_width(), config.target_width),
        t2_("target.conv2", config.target_width, config.target_width),
        t_head_("target.head", {config.target_width, config.target_width, 1}),
        t_value_("target.value", {config.target_width, config.target_width, 1}),
        r1_("reference.conv1", config.reference_input(), config.reference_width),
        r2_("reference.conv2", config.reference_width, config.reference_width),
        r_head_("reference.head", {config.reference_width, config.reference_width / 2, 1}),
        s1_("use.conv1", config.reference_input(), config.reference_width),
        s2_("use.conv2", config.reference_width, config.reference_width),
        s_head_("use.head", {config.reference_width, config.reference_width / 2, 1}),
        r_value_("reference.value", {config.reference_input(), config.reference_width / 2, 1}) {
    if (config.hidden < 4 || config.hidden % 4 != 0)
      throw Error("learned policy: hidden must be a positive multiple of 4, got " +
                  std::to_string(config.hidden));
    collect();
  }

  void init(Rng& rng) override {
    location_.init(rng);
    lstm_.init(rng);
    for (auto* c : {&t1_, &t2_, &r1_, &r2_, &s1_, &s2_}) c->init(rng);
    for (auto* m : {&t_head_, &t_value_, &r_head_, &s_head_, &r_value_}) m->init(rng);
  }
  void zero_value_outputs() override { zero_last_layers({&t_value_, &r_value_}); }
  void zero_policy_outputs() override { zero_last_layers({&t_head_, &r_head_, &s_head_}); }

  void begin_image(const nn::ConstRef& boxes, const nn::ConstRef& centres, int num_concepts,
                   bool record, int max_rounds, const SpatialFacts* facts = nullptr) override {
    start_image(boxes, num_concepts, record, facts);
    boxes_ = boxes;
    rounds_cache_.start(record, max_rounds);
    nn::spatial_affinity(centres, alpha_, true);
    alpha_raw_.resize(k_, k_);
    nn::spatial_affinity(centres, alpha_raw_, false);
    // Slot affinity: slot (k, a) mixes with (j, a) only.
    const int kc = k_ * c_;
    alpha_slots_.setZero(kc, kc);
    for (int k = 0; k < k_; ++k)
      for (int j = 0; j < k_; ++j)
        for (int a = 0; a < c_; ++a) alpha_slots_(k * c_ + a, j * c_ + a) = alpha_(k, j);
    location_.forward(boxes_, loc_cache_);
    const int s = config_.slot_width();
    h0_.setZero(kc, s);
    c0_.setZero(kc, s);
    dloc_.setZero(k_, 2);
  }

  const CurioRound& round(int t) const override { return rounds_cache_[t]; }
  CurioRound& round(int t) override { return rounds_cache_[t]; }

  CurioRound& forward_target(const RoundInput& in) override {
    CurioRound& r = rounds_cache_.open(rounds_);
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    const Matrix& h_prev = rounds_ == 0 ? h0_ : rounds_cache_[rounds_ - 1].lstm.h;
    const Matrix& c_prev = rounds_ == 0 ? c0_ : rounds_cache_[rounds_ - 1].lstm.c;
    // LSTM input: per slot its channels, the object's mean channels and the object's mean
    // previous state.
    const int nch = config_.channels();
    r.u.resize(kc, 2 * nch + s);
    const Matrix& loc = loc_cache_.out;
    const double inv_c = 1.0 / c_;
    for (int k = 0; k < k_; ++k) {
      for (int a = 0; a < c_; ++a)
        for (int ch = 0; ch < nch; ++ch) r.u(k * c_ + a, ch) = slot_channel(in, loc, k, a, ch);
      for (int ch = 0; ch < nch; ++ch) {
        double m = 0.0;
        for (int a = 0; a < c_; ++a) m += r.u(k * c_ + a, ch);
        for (int a = 0; a < c_; ++a) r.u(k * c_ + a, nch + ch) = m * inv_c;
      }
      for (int q = 0; q < s; ++q) {
        double m = 0.0;
        for (int a = 0; a < c_; ++a) m += h_prev(k * c_ + a, q);
        for (int a = 0; a < c_; ++a) r.u(k * c_ + a, 2 * nch + q) = m * inv_c;
      }
    }
    lstm_.forward(r.u, h_prev, c_prev, r.lstm);
    // Target branch.
    const Matrix& h = r.lstm.h;
    t1_.forward(alpha_slots_, h, r.t1);
    t2_.forward(alpha_slots_, r.t1.out, r.t2);
    t_head_.forward(r.t2.out, r.t_head);
    r.t_pool = r.t2.out.colwise().mean();
    t_value_.forward(r.t_pool, r.t_value);
    finish_target(in, r.t_head.out, r.t_value.out, r);
    return r;
  }

  CurioRound& forward_reference(int target_slot) override {
    CurioRound& r = rounds_cache_[rounds_ - 1];
    if (!start_reference(target_slot, r)) return r;
    const int s = config_.slot_width();
    const int kt = target_slot / c_;
    const Matrix& h = r.lstm.h;
    r.hbar.resize(k_, s);
    r.hmax.resize(k_, s);
    r.hmax_arg.resize(k_, s);
    for (int k = 0; k < k_; ++k)
      for (int q = 0; q < s; ++q) {
        double m = 0.0, best = -std::numeric_limits<double>::infinity();
        int arg = 0;
        for (int a = 0; a < c_; ++a) {
          const double v = h(k * c_ + a, q);
          m += v;
          if (v > best) best = v, arg = a;
        }
        r.hbar(k, q) = m / c_;
        r.hmax(k, q) = best;
        r.hmax_arg(k, q) = arg;
      }
    const int n = k_ - 1;
    r.xref.resize(n, config_.reference_input());
    r.alpha_ref.resize(n, n);
    for (int i = 0; i < n; ++i) {
      const int j = candidate_object(i, kt);
      r.xref.block(i, 0, 1, s) = h.row(target_slot);
      r.xref.block(i, s, 1, s) = r.hbar.row(kt);
      r.xref.block(i, 2 * s, 1, s) = r.hbar.row(j);
      r.xref.block(i, 3 * s, 1, s) = r.hmax.row(j);
      r.xref(i, 4 * s) = alpha_raw_(kt, j);
      if (config_.spatial_inputs) r.xref(i, 4 * s + 1) = facts_.closest(kt, j);
      double row_sum = 0.0;
      for (int i2 = 0; i2 < n; ++i2) row_sum += alpha_raw_(j, candidate_object(i2, kt));
      for (int i2 = 0; i2 < n; ++i2)
        r.alpha_ref(i, i2) = alpha_raw_(j, candidate_object(i2, kt)) / row_sum;
    }
    r1_.forward(r.alpha_ref, r.xref, r.r1);
    r2_.forward(r.alpha_ref, r.r1.out, r.r2);
    r_head_.forward(r.r2.out, r.r_head);
    reference_distribution(r.r_head.out, r);
    s1_.forward(r.alpha_ref, r.xref, r.s1);
    s2_.forward(r.alpha_ref, r.s1.out, r.s2);
    r.u_pool = r.s2.out.colwise().mean();
    s_head_.forward(r.u_pool, r.s_head);
    r.logit_use = r.s_head.out(0, 0);
    r.p_use = nn::sigmoid(r.logit_use);
    r.x_pool = r.xref.colwise().mean();
    r_value_.forward(r.x_pool, r.r_value);
    r.v_reference = r.r_value.out(0, 0);
    return r;
  }

 private:
  void collect() {
    location_.collect(params_);
    lstm_.collect(params_);
    t1_.collect(params_);
    t2_.collect(params_);
    t_head_.collect(params_);
    t_value_.collect(params_);
    r1_.collect(params_);
    r2_.collect(params_);
    r_head_.collect(params_);
    s1_.collect(params_);
    s2_.collect(params_);
    s_head_.collect(params_);
    r_value_.collect(params_);
  }

  void begin_backward() override {
    const int kc = k_ * c_;
    dh_.resize(rounds_);
    for (int t = 0; t < rounds_; ++t) dh_[t].setZero(kc, config_.slot_width());
  }

  // Round t's head gradients into the branches; dL/dh_t into dh_[t].
  void backward_round(int t, const HeadGradients& g) override {
    CurioRound& r = round(t);
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    const RoundAction& act = r.action;
    Matrix& dh = dh_[t];
    t_head_.backward(r.t2.out, r.t_head, g.target_scores, &dt2_);
    t_value_.backward(r.t_pool, r.t_value, g.target_value, &dpool_);
    dt2_.rowwise() += dpool_.row(0) / static_cast<double>(kc);
    t2_.backward(alpha_slots_, r.t1.out, r.t2, dt2_, &dt1_);
    t1_.backward(alpha_slots_, r.lstm.h, r.t1, dt1_, &dtmp_);
    dh += dtmp_;
    if (!r.has_reference) return;
    // Reference branch.
    const int n = k_ - 1;
    const int kt = act.slot / c_;
    s_head_.backward(r.u_pool, r.s_head, g.use_logit, &dpool_);
    ds2_.resize(n, config_.reference_width);
    for (int i = 0; i < n; ++i) ds2_.row(i) = dpool_.row(0) / static_cast<double>(n);
    s2_.backward(r.alpha_ref, r.s1.out, r.s2, ds2_, &ds1_);
    s1_.backward(r.alpha_ref, r.xref, r.s1, ds1_, &dxref_);
    r_head_.backward(r.r2.out, r.r_head, g.reference_scores, &dr2_);
    r2_.backward(r.alpha_ref, r.r1.out, r.r2, dr2_, &dr1_);
    r1_.backward(r.alpha_ref, r.xref, r.r1, dr1_, &dtmp_);
    dxref_ += dtmp_;
    r_value_.backward(r.x_pool, r.r_value, g.reference_value, &dpool_);
    for (int i = 0; i < n; ++i) dxref_.row(i) += dpool_.row(0) / static_cast<double>(n);
    // Scatter dL/dxref into dL/dh_t.
    dhbar_.setZero(k_, s);
    for (int i = 0; i < n; ++i) {
      const int j = candidate_object(i, kt);
      dh.row(act.slot) += dxref_.block(i, 0, 1, s);
      dhbar_.row(kt) += dxref_.block(i, s, 1, s);
      dhbar_.row(j) += dxref_.block(i, 2 * s, 1, s);
      for (int q = 0; q < s; ++q) dh(j * c_ + r.hmax_arg(j, q), q) += dxref_(i, 3 * s + q);
    }
    for (int k = 0; k < k_; ++k)
      for (int a = 0; a < c_; ++a) dh.row(k * c_ + a) += dhbar_.row(k) / static_cast<double>(c_);
  }

  // BPTT over the image's rounds; the location MLP's gradient at the end.
  void backward_through_time() override {
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    carry_h_.setZero(kc, s);
    carry_c_.setZero(kc, s);
    dloc_.setZero(k_, 2);
    const double inv_c = 1.0 / c_;
    const int nch = config_.channels();
    for (int t = rounds_ - 1; t >= 0; --t) {
      CurioRound& r = round(t);
      dh_total_ = dh_[t] + carry_h_;
      lstm_.backward(r.lstm, dh_total_, carry_c_, &du_, &dh_prev_, &dc_prev_, scratch_);
      carry_c_ = dc_prev_;
      carry_h_ = dh_prev_;
      for (int k = 0; k < k_; ++k) {
        // The mean-of-h_{t-1} input: each slot of object k gets 1/C of the object's sum.
        for (int q = 0; q < s; ++q) {
          double m = 0.0;
          for (int a = 0; a < c_; ++a) m += du_(k * c_ + a, 2 * nch + q);
          for (int a = 0; a < c_; ++a) carry_h_(k * c_ + a, q) += m * inv_c;
        }
        // Location channels 1-2, directly and through the concept mean (C copies / C).
        for (int ch = 1; ch <= 2; ++ch) {
          double g = 0.0;
          for (int a = 0; a < c_; ++a) g += du_(k * c_ + a, ch) + du_(k * c_ + a, nch + ch);
          dloc_(k, ch - 1) += g;
        }
      }
    }
    location_.backward(boxes_, loc_cache_, dloc_, nullptr);
  }

  nn::Mlp location_;
  nn::LstmCell lstm_;
  detail::ContextConv t1_, t2_;
  nn::Mlp t_head_, t_value_;
  detail::ContextConv r1_, r2_;
  nn::Mlp r_head_;
  detail::ContextConv s1_, s2_;
  nn::Mlp s_head_, r_value_;

  // Per-image state.
  Matrix boxes_, alpha_, alpha_raw_, alpha_slots_, h0_, c0_;
  nn::MlpCache loc_cache_;
  RoundBuffer<CurioRound> rounds_cache_;
  // Backward scratch.
  std::vector<Matrix> dh_;
  Matrix dpool_, dt2_, dt1_, dtmp_, ds2_, ds1_, dxref_, dr2_, dr1_, dhbar_;
  Matrix carry_h_, carry_c_, dh_total_, du_, dh_prev_, dc_prev_, dloc_;
  nn::LstmBackwardScratch scratch_;
};

}  // namespace curio::learned
