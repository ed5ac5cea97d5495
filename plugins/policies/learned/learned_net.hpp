// SPDX-License-Identifier: MIT
// The learned question policy's network (paper appendix "Question Generator"): an LSTM over
// the (object, concept) slots, graph convolutions with a spatial affinity, a target head, a
// reference head, a use-reference head and value heads, with a written-out backward pass
// through the dialog of one image (BPTT) and the advantage actor-critic loss.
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
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>
#include <curio/nn/adam.hpp>
#include <curio/nn/graph_conv.hpp>
#include <curio/nn/linear.hpp>
#include <curio/nn/lstm.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/param.hpp>
#include <curio/rng.hpp>
#include <curio/spatial.hpp>

namespace curio::learned {

using nn::Matrix;
using nn::Vector;

/// The paper's input channels per (object, concept) slot.
inline constexpr int kPaperChannels = 8;
/// Object-level spatial channels added when NetConfig::spatial_inputs.
inline constexpr int kSpatialChannels = 2;

/// Which one-hot entries cannot be targets.
enum class Mask {
  kNone,      ///< every entry is choosable; the network must learn to avoid known ones
  kAnswered,  ///< entries the Oracle answered; beliefs from the visual system stay choosable
  kAll,       ///< every one-hot entry
};

/// Architecture choices; a checkpoint records them and refuses a network built otherwise.
struct NetConfig {
  int hidden = 64;        ///< LSTM units per object at 4 concepts; S = hidden / 4 per slot
  int target_width = 16;  ///< width of the target branch's convolutions and MLP
  int reference_width = 64;  ///< width of the reference and use branches' convolutions
  Mask mask = Mask::kAll;    ///< which one-hot entries get probability 0 as targets
  /// Adds a slot channel: the entry is one-hot from the visual system (f_v), not from an
  /// answer, so that the network can learn when to verify what it saw.
  bool source_input = false;
  /// Adds the spatial facts of the graph's edges: per object, "has an absolute position
  /// word" and the best reliability of a reference it is the closest to; per reference
  /// candidate, "the target is the closest thing in its relation to it".
  bool spatial_inputs = true;
  int slot_width() const { return hidden / 4; }
  int channels() const {
    return kPaperChannels + (spatial_inputs ? kSpatialChannels : 0) + (source_input ? 1 : 0);
  }
  int pair_features() const { return spatial_inputs ? 2 : 1; }
  int reference_input() const { return 4 * slot_width() + pair_features(); }
};

/// Loss weights of the advantage actor-critic update.
struct LossOptions {
  double gamma = 0.99;          ///< discount of the within-dialog return
  double value_weight = 0.5;    ///< c_v in c_v/2 (V - R)^2
  double entropy_weight = 0.01; ///< beta, on H(target) + H(use) + H(reference)
  double epsilon = 0.1;         ///< uniform share of the behaviour policy
};

/// What the network sees of round t besides its own recurrent state.
struct RoundInput {
  const Matrix* entropy = nullptr;  ///< K x C normalised entropies H(p_k^a) / log n_a
  int last_target_slot = -1;        ///< k * C + a of round t-1, or -1
  int last_reference = -1;          ///< reference object of round t-1, or -1
  bool last_valid = false;          ///< the Oracle answered round t-1
  /// K x C, 1 where the entry is one-hot from the visual system (needed with
  /// NetConfig::source_input or Mask::kAnswered).
  const Matrix* from_vision = nullptr;
};

/// Spatial facts of one image's boxes (the graph's edges, "trivially recognizable from
/// bounding box coordinates" in the paper), for NetConfig::spatial_inputs.
struct SpatialFacts {
  Vector extreme;  ///< K: 1 when the object has an absolute position word (P)
  Matrix closest;  ///< K x K: (k, j) = 1 when k is the closest thing in R(k, j) to j (L)
};

/// The composer's P and L words (curio/spatial.hpp) for every object and pair.
inline void spatial_facts(const std::vector<Box>& boxes, double width, double height,
                          SpatialFacts& out) {
  const int k = static_cast<int>(boxes.size());
  out.extreme.resize(k);
  out.closest.setZero(k, k);
  for (int i = 0; i < k; ++i) {
    out.extreme(i) = absolute_position(boxes, i) != Position::none ? 1.0 : 0.0;
    for (int j = 0; j < k; ++j)
      if (j != i) {
        const Relation r = relation_between(boxes[i], boxes[j], width, height);
        out.closest(i, j) = is_closest_in_relation(boxes, i, j, r) ? 1.0 : 0.0;
      }
  }
}

/// The actions taken in one round (slot = k * C + a; reference -1 when none).
struct RoundAction {
  int slot = 0;
  bool use_reference = false;
  int reference = -1;
};

/// Sums over one image's dialog, for statistics.
struct ImageLoss {
  double total = 0.0;  ///< the surrogate loss (what the gradient is of)
  double policy = 0.0, value = 0.0, entropy = 0.0;
  double advantage = 0.0;  ///< sum of target advantages
  double ret = 0.0;        ///< sum of returns
  int rounds = 0;
};

/// Per-round advantages, kept constant (detached) in the policy-gradient terms.
struct Advantages {
  std::vector<double> target, reference;
};

namespace detail {

inline double clamp_log(double p) { return std::log(std::max(p, 1e-300)); }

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
struct RoundCache {
  nn::LstmStep lstm;
  Matrix u;  ///< LSTM input
  // Target branch.
  detail::ContextConv::Cache t1, t2;
  nn::MlpCache t_head, t_value;
  Matrix t_pool;
  Vector pi;  ///< target distribution (0 on masked slots)
  std::vector<unsigned char> choosable;  ///< per slot: may be picked (NetConfig::mask)
  int num_choosable = 0;
  double v_target = 0.0;
  // Reference branch (only when K > 1).
  bool has_reference = false;
  Matrix hbar, hmax, alpha_ref, xref, x_pool, u_pool;
  Eigen::MatrixXi hmax_arg;  ///< K x S: concept index holding each max
  detail::ContextConv::Cache r1, r2, s1, s2;
  nn::MlpCache r_head, s_head, r_value;
  Vector rho;  ///< reference distribution over the K-1 candidates
  double p_use = 0.0, logit_use = 0.0, v_reference = 0.0;
  int ref_target_slot = -1;  ///< target slot the reference branch was run for
  // Taken actions and the reward that followed.
  RoundAction action;
  double reward = 0.0;
};

/// The policy network with its parameters, per-image forward state and backward pass.
/// One image at a time: begin_image(), then per round forward_target() and
/// forward_reference(), then finish_image() (loss and, when training, gradients).
class PolicyNet {
 public:
  explicit PolicyNet(const NetConfig& config = NetConfig())
      : config_(config),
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
  PolicyNet(const PolicyNet&) = delete;
  PolicyNet& operator=(const PolicyNet&) = delete;

  const NetConfig& config() const { return config_; }
  NetConfig& mutable_config() { return config_; }
  const nn::ParameterSet& parameters() const { return params_; }

  void init(Rng& rng) {
    location_.init(rng);
    lstm_.init(rng);
    for (auto* c : {&t1_, &t2_, &r1_, &r2_, &s1_, &s2_}) c->init(rng);
    for (auto* m : {&t_head_, &t_value_, &r_head_, &s_head_, &r_value_}) m->init(rng);
  }

  /// Starts an image: K boxes as normalised (x1/W, y1/H, x2/W, y2/H) rows, their centres (any
  /// unit) and C concepts. `record` keeps every round for finish_image(); `max_rounds`
  /// reserves that many round caches.
  /// `facts` is required with NetConfig::spatial_inputs (else ignored).
  void begin_image(const nn::ConstRef& boxes, const nn::ConstRef& centres, int num_concepts,
                   bool record, int max_rounds, const SpatialFacts* facts = nullptr) {
    k_ = static_cast<int>(boxes.rows());
    c_ = num_concepts;
    record_ = record;
    rounds_ = 0;
    if (k_ < 1 || c_ < 1) throw Error("learned policy: an image needs objects and concepts");
    boxes_ = boxes;
    if (config_.spatial_inputs) {
      if (!facts || facts->extreme.size() != k_ || facts->closest.rows() != k_)
        throw Error("learned policy: spatial inputs need the image's spatial facts");
      facts_.extreme = facts->extreme;
      facts_.closest = facts->closest;
    }
    const int need = record ? std::max(max_rounds, 1) : 2;
    if (static_cast<int>(rounds_cache_.size()) < need) rounds_cache_.resize(need);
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

  int num_objects() const { return k_; }
  int num_concepts() const { return c_; }
  int rounds() const { return rounds_; }
  const RoundCache& round(int t) const { return rounds_cache_[slot_of(t)]; }
  RoundCache& round(int t) { return rounds_cache_[slot_of(t)]; }

  /// Round t = rounds() + 1: the LSTM step and the target branch. Returns the round's cache
  /// (pi, v_target filled). The reference branch waits for the chosen target.
  RoundCache& forward_target(const RoundInput& in) {
    if (record_ && rounds_ >= static_cast<int>(rounds_cache_.size()))
      rounds_cache_.resize(rounds_cache_.size() * 2);
    RoundCache& r = rounds_cache_[slot_of(rounds_)];
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    const Matrix& h_prev = rounds_ == 0 ? h0_ : rounds_cache_[slot_of(rounds_ - 1)].lstm.h;
    const Matrix& c_prev = rounds_ == 0 ? c0_ : rounds_cache_[slot_of(rounds_ - 1)].lstm.c;
    // LSTM input.
    const int nch = config_.channels();
    r.u.resize(kc, 2 * nch + s);
    const Matrix& loc = loc_cache_.out;
    const double inv_c = 1.0 / c_;
    for (int k = 0; k < k_; ++k) {
      for (int a = 0; a < c_; ++a) {
        const int slot = k * c_ + a;
        r.u(slot, 0) = (*in.entropy)(k, a);
        r.u(slot, 1) = loc(k, 0);
        r.u(slot, 2) = loc(k, 1);
        const bool tgt = slot == in.last_target_slot;
        const bool ref = k == in.last_reference;
        r.u(slot, 3) = tgt ? 1.0 : 0.0;
        r.u(slot, 4) = ref ? 1.0 : 0.0;
        r.u(slot, 5) = in.last_reference >= 0 ? 1.0 : 0.0;
        r.u(slot, 6) = tgt && in.last_valid ? 1.0 : 0.0;
        r.u(slot, 7) = ref && in.last_valid ? 1.0 : 0.0;
        int ch = kPaperChannels;
        if (config_.spatial_inputs) {
          r.u(slot, ch++) = facts_.extreme(k);
          r.u(slot, ch++) = groundable(in, k);
        }
        if (config_.source_input) r.u(slot, ch++) = (*in.from_vision)(k, a);
      }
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
    r.v_target = r.t_value.out(0, 0);
    // Softmax over the choosable slots (all of them when the mask leaves none).
    r.choosable.resize(kc);
    r.num_choosable = 0;
    for (int q = 0; q < kc; ++q) {
      r.choosable[q] = choosable(in, q) ? 1 : 0;
      r.num_choosable += r.choosable[q];
    }
    if (r.num_choosable == 0) {
      std::fill(r.choosable.begin(), r.choosable.end(), 1);
      r.num_choosable = kc;
    }
    double zmax = -std::numeric_limits<double>::infinity();
    for (int q = 0; q < kc; ++q)
      if (r.choosable[q]) zmax = std::max(zmax, r.t_head.out(q, 0));
    r.pi.resize(kc);
    double sum = 0.0;
    for (int q = 0; q < kc; ++q) {
      r.pi(q) = r.choosable[q] ? std::exp(r.t_head.out(q, 0) - zmax) : 0.0;
      sum += r.pi(q);
    }
    r.pi /= sum;
    r.has_reference = false;
    r.ref_target_slot = -1;
    r.action = RoundAction{};
    r.reward = 0.0;
    ++rounds_;
    return r;
  }

  /// The reference and use branches of the latest round, for the chosen target slot.
  /// Fills rho, p_use, v_reference (nothing when K = 1).
  RoundCache& forward_reference(int target_slot) {
    RoundCache& r = rounds_cache_[slot_of(rounds_ - 1)];
    r.ref_target_slot = target_slot;
    r.has_reference = k_ > 1;
    if (!r.has_reference) return r;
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
    r.rho.resize(n);
    const double zmax = r.r_head.out.col(0).maxCoeff();
    for (int i = 0; i < n; ++i) r.rho(i) = std::exp(r.r_head.out(i, 0) - zmax);
    r.rho /= r.rho.sum();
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

  /// Object index of candidate i when the target object is kt (candidates skip kt).
  static int candidate_object(int i, int kt) { return i < kt ? i : i + 1; }

  /// Returns R_t = sum_{tau >= t} gamma^(tau - t) r_tau of the recorded rounds.
  std::vector<double> returns(double gamma) const {
    std::vector<double> ret(rounds_);
    double g = 0.0;
    for (int t = rounds_ - 1; t >= 0; --t) {
      g = round(t).reward + gamma * g;
      ret[t] = g;
    }
    return ret;
  }

  /// Advantages R_t - V at the current parameters (what finish_image() detaches).
  Advantages advantages(double gamma) const {
    const std::vector<double> ret = returns(gamma);
    Advantages a;
    for (int t = 0; t < rounds_; ++t) {
      a.target.push_back(ret[t] - round(t).v_target);
      a.reference.push_back(round(t).has_reference ? ret[t] - round(t).v_reference : 0.0);
    }
    return a;
  }

  /// The A2C loss of the recorded dialog and, when `backward`, its gradient ADDED to the
  /// parameters' grad (scaled by `grad_scale`). `fixed` replaces the detached advantages
  /// (for finite-difference checks); null: computed from the current values.
  ImageLoss finish_image(const LossOptions& o, bool backward, double grad_scale = 1.0,
                         const Advantages* fixed = nullptr) {
    if (!record_) throw Error("learned policy: finish_image() needs a recorded dialog");
    ImageLoss loss;
    const std::vector<double> ret = returns(o.gamma);
    const Advantages own = fixed ? Advantages{} : advantages(o.gamma);
    const Advantages& adv = fixed ? *fixed : own;
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    const double eps = o.epsilon;
    if (backward) {
      dh_.resize(rounds_);
      for (int t = 0; t < rounds_; ++t) dh_[t].setZero(kc, s);
    }
    for (int t = 0; t < rounds_; ++t) {
      RoundCache& r = round(t);
      const RoundAction& act = r.action;
      ++loss.rounds;
      loss.ret += ret[t];
      loss.advantage += adv.target[t];
      // --- target: -A log mu(slot) - beta H(pi) + c_v/2 (V - R)^2
      const double pi_a = r.pi(act.slot);
      const double mu_a = (1.0 - eps) * pi_a + eps / r.num_choosable;
      double h_pi = 0.0;
      for (int q = 0; q < kc; ++q)
        if (r.pi(q) > 0.0) h_pi -= r.pi(q) * std::log(r.pi(q));
      const double dv_t = r.v_target - ret[t];
      loss.policy += -adv.target[t] * detail::clamp_log(mu_a);
      loss.entropy += h_pi;
      loss.value += 0.5 * dv_t * dv_t;
      loss.total += -adv.target[t] * detail::clamp_log(mu_a) - o.entropy_weight * h_pi +
                    o.value_weight * 0.5 * dv_t * dv_t;
      // --- reference and use
      double ent_use = 0.0;
      if (r.has_reference) {
        const double p = r.p_use;
        const double mu_use = act.use_reference ? (1.0 - eps) * p + eps / 2
                                                : (1.0 - eps) * (1.0 - p) + eps / 2;
        ent_use = -(p > 0 ? p * std::log(p) : 0.0) - (p < 1 ? (1 - p) * std::log(1 - p) : 0.0);
        double h_rho = 0.0;
        for (int i = 0; i < k_ - 1; ++i)
          if (r.rho(i) > 0.0) h_rho -= r.rho(i) * std::log(r.rho(i));
        double lp = detail::clamp_log(mu_use);
        if (act.use_reference) {
          const int ci = act.reference < act.slot / c_ ? act.reference : act.reference - 1;
          const double mu_r = (1.0 - eps) * r.rho(ci) + eps / (k_ - 1);
          lp += detail::clamp_log(mu_r);
        }
        const double dv_r = r.v_reference - ret[t];
        loss.policy += -adv.reference[t] * lp;
        loss.entropy += ent_use + h_rho;
        loss.value += 0.5 * dv_r * dv_r;
        loss.total += -adv.reference[t] * lp - o.entropy_weight * (ent_use + h_rho) +
                      o.value_weight * 0.5 * dv_r * dv_r;
      }
      if (backward) backward_round(t, r, adv.target[t], adv.reference[t], ret[t], o, grad_scale);
    }
    if (backward) backward_through_time(grad_scale);
    return loss;
  }

 private:
  bool choosable(const RoundInput& in, int slot) const {
    const int k = slot / c_, a = slot % c_;
    switch (config_.mask) {
      case Mask::kNone: return true;
      case Mask::kAnswered: return (*in.entropy)(k, a) > 0.0 || (*in.from_vision)(k, a) > 0.0;
      case Mask::kAll: break;
    }
    return (*in.entropy)(k, a) > 0.0;
  }
  // max over objects j that k is the closest to (L) of j's reliability 1 - U_j.
  double groundable(const RoundInput& in, int k) const {
    double best = 0.0;
    for (int j = 0; j < k_; ++j)
      if (facts_.closest(k, j) > 0.0) best = std::max(best, 1.0 - in.entropy->row(j).mean());
    return best;
  }
  size_t slot_of(int t) const { return static_cast<size_t>(record_ ? t : t % 2); }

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

  // Gradients of round t's loss terms into the heads and branches; dL/dh_t into dh_[t].
  void backward_round(int t, RoundCache& r, double adv_t, double adv_r, double ret,
                      const LossOptions& o, double scale) {
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    const double eps = o.epsilon;
    const RoundAction& act = r.action;
    Matrix& dh = dh_[t];
    // Target scores: d(-A log mu)/dz = -A (1-eps) pi_a / mu_a (e_a - pi); entropy:
    // d(-beta H)/dz = beta pi (log pi + H). Masked slots have pi = 0 and get nothing.
    const double pi_a = r.pi(act.slot);
    const double mu_a = (1.0 - eps) * pi_a + eps / r.num_choosable;
    const double coef = -adv_t * (1.0 - eps) * pi_a / mu_a;
    double h_pi = 0.0;
    for (int q = 0; q < kc; ++q)
      if (r.pi(q) > 0.0) h_pi -= r.pi(q) * std::log(r.pi(q));
    dz_.resize(kc, 1);
    for (int q = 0; q < kc; ++q) {
      const double p = r.pi(q);
      double g = coef * ((q == act.slot ? 1.0 : 0.0) - p);
      if (p > 0.0) g += o.entropy_weight * p * (std::log(p) + h_pi);
      dz_(q, 0) = scale * g;
    }
    t_head_.backward(r.t2.out, r.t_head, dz_, &dt2_);
    dv_.resize(1, 1);
    dv_(0, 0) = scale * o.value_weight * (r.v_target - ret);
    t_value_.backward(r.t_pool, r.t_value, dv_, &dpool_);
    dt2_.rowwise() += dpool_.row(0) / static_cast<double>(kc);
    t2_.backward(alpha_slots_, r.t1.out, r.t2, dt2_, &dt1_);
    t1_.backward(alpha_slots_, r.lstm.h, r.t1, dt1_, &dtmp_);
    dh += dtmp_;
    if (!r.has_reference) return;
    // Reference branch.
    const int n = k_ - 1;
    const int kt = act.slot / c_;
    const double p = r.p_use;
    // Use decision: mu(1) = (1-eps) p + eps/2, mu(0) = (1-eps)(1-p) + eps/2; dp/dl = p(1-p).
    const double mu_use = act.use_reference ? (1.0 - eps) * p + eps / 2
                                            : (1.0 - eps) * (1.0 - p) + eps / 2;
    const double dlogmu = (act.use_reference ? 1.0 : -1.0) * (1.0 - eps) * p * (1.0 - p) / mu_use;
    // H_b(sigmoid(l)): dH/dl = -l p (1-p).
    const double dl = -adv_r * dlogmu + o.entropy_weight * r.logit_use * p * (1.0 - p);
    dv_(0, 0) = scale * dl;
    s_head_.backward(r.u_pool, r.s_head, dv_, &dpool_);
    ds2_.resize(n, config_.reference_width);
    for (int i = 0; i < n; ++i) ds2_.row(i) = dpool_.row(0) / static_cast<double>(n);
    s2_.backward(r.alpha_ref, r.s1.out, r.s2, ds2_, &ds1_);
    s1_.backward(r.alpha_ref, r.xref, r.s1, ds1_, &dxref_);
    // Reference choice (only its entropy when no reference was used).
    double h_rho = 0.0;
    for (int i = 0; i < n; ++i)
      if (r.rho(i) > 0.0) h_rho -= r.rho(i) * std::log(r.rho(i));
    int ci = -1;
    double rcoef = 0.0;
    if (act.use_reference) {
      ci = act.reference < kt ? act.reference : act.reference - 1;
      const double mu_r = (1.0 - eps) * r.rho(ci) + eps / n;
      rcoef = -adv_r * (1.0 - eps) * r.rho(ci) / mu_r;
    }
    dy_.resize(n, 1);
    for (int i = 0; i < n; ++i) {
      const double q = r.rho(i);
      double g = rcoef * ((i == ci ? 1.0 : 0.0) - q);
      if (q > 0.0) g += o.entropy_weight * q * (std::log(q) + h_rho);
      dy_(i, 0) = scale * g;
    }
    r_head_.backward(r.r2.out, r.r_head, dy_, &dr2_);
    r2_.backward(r.alpha_ref, r.r1.out, r.r2, dr2_, &dr1_);
    r1_.backward(r.alpha_ref, r.xref, r.r1, dr1_, &dtmp_);
    dxref_ += dtmp_;
    dv_(0, 0) = scale * o.value_weight * (r.v_reference - ret);
    r_value_.backward(r.x_pool, r.r_value, dv_, &dpool_);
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
    (void)ret;
  }

  // BPTT over the image's rounds; the location MLP's gradient at the end.
  void backward_through_time(double scale) {
    (void)scale;
    const int s = config_.slot_width();
    const int kc = k_ * c_;
    carry_h_.setZero(kc, s);
    carry_c_.setZero(kc, s);
    dloc_.setZero(k_, 2);
    const double inv_c = 1.0 / c_;
    const int nch = config_.channels();
    for (int t = rounds_ - 1; t >= 0; --t) {
      RoundCache& r = round(t);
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
          for (int a = 0; a < c_; ++a)
            g += du_(k * c_ + a, ch) + du_(k * c_ + a, nch + ch);
          dloc_(k, ch - 1) += g;
        }
      }
    }
    location_.backward(boxes_, loc_cache_, dloc_, nullptr);
  }

  NetConfig config_;
  nn::Mlp location_;
  nn::LstmCell lstm_;
  detail::ContextConv t1_, t2_;
  nn::Mlp t_head_, t_value_;
  detail::ContextConv r1_, r2_;
  nn::Mlp r_head_;
  detail::ContextConv s1_, s2_;
  nn::Mlp s_head_, r_value_;
  nn::ParameterSet params_;

  // Per-image state.
  int k_ = 0, c_ = 0, rounds_ = 0;
  bool record_ = false;
  Matrix boxes_, alpha_, alpha_raw_, alpha_slots_, h0_, c0_;
  SpatialFacts facts_;
  nn::MlpCache loc_cache_;
  std::vector<RoundCache> rounds_cache_;
  // Backward scratch.
  std::vector<Matrix> dh_;
  Matrix dz_, dv_, dpool_, dt2_, dt1_, dtmp_, ds2_, ds1_, dxref_, dy_, dr2_, dr1_, dhbar_;
  Matrix carry_h_, carry_c_, dh_total_, du_, dh_prev_, dc_prev_, dloc_;
  nn::LstmBackwardScratch scratch_;
};

}  // namespace curio::learned
