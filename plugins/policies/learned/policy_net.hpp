// SPDX-License-Identifier: MIT
// What every network of the learned policy shares: its configuration, what it sees per
// round, what it outputs (pi over slots, rho over reference candidates, the use-reference
// probability, two values), and the advantage actor-critic loss of one image's dialog with
// the gradient of that loss at the heads' scores. Each architecture (curio_net.hpp,
// paper_net.hpp) only says how scores come from inputs and how their gradients flow back.
//
// Slots: K objects x C concepts, slot = k * C + a. Per slot the paper's 8 channels are
//   [H(p)/log n, loc_x, loc_y, last target, last reference, used a reference, target answer
//    valid, reference answer valid], then the optional spatial (2) and source (1) channels.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>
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

/// Which network computes the scores (docs/learned_policy.md compares them).
enum class Architecture {
  kCurio,  ///< per-slot LSTM with shared weights, self-weighted row-normalised convolutions
  kPaper,  ///< the paper's appendix network: per-object LSTM, z' = relu(sum_j alpha_ij W z_j)
};

/// Which one-hot entries cannot be targets.
enum class Mask {
  kNone,      ///< every entry is choosable; the network must learn to avoid known ones
  kAnswered,  ///< entries the Oracle answered; beliefs from the visual system stay choosable
  kAll,       ///< every one-hot entry
};

/// Architecture choices; a checkpoint records them and refuses a network built otherwise.
struct NetConfig {
  Architecture architecture = Architecture::kCurio;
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
  /// Concepts per object the paper network is built for (its LSTM is K x (8 C) -> K x (C S));
  /// the curio network serves any number and ignores it.
  int concepts = 4;
  /// The paper network with a self term in every graph convolution,
  /// z' = relu(W_s z_i + sum_j alpha_ij W z_j): without it every node of a layer is a
  /// weighted mean of the same rows (alpha >= exp(-1)), so objects become indistinguishable
  /// (docs/learned_policy.md). Ignored by the curio network, which always has one.
  bool self_weight = false;
  int slot_width() const { return hidden / 4; }
  int channels() const {
    return kPaperChannels + (spatial_inputs ? kSpatialChannels : 0) + (source_input ? 1 : 0);
  }
  int pair_features() const { return spatial_inputs ? 2 : 1; }
  int reference_input() const { return 4 * slot_width() + pair_features(); }
};

inline const char* architecture_name(Architecture a) {
  return a == Architecture::kPaper ? "paper" : "curio";
}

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

/// What a network outputs for one round, and what was done with it.
struct RoundOutputs {
  Vector pi;  ///< target distribution over the K x C slots (0 on masked slots)
  std::vector<unsigned char> choosable;  ///< per slot: may be picked (NetConfig::mask)
  int num_choosable = 0;
  double v_target = 0.0;
  bool has_reference = false;  ///< the reference branch ran (K > 1)
  Vector rho;  ///< reference distribution over the K-1 candidates
  double p_use = 0.0, logit_use = 0.0, v_reference = 0.0;
  int ref_target_slot = -1;  ///< target slot the reference branch was run for
  RoundAction action;
  double reward = 0.0;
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
}  // namespace detail

/// A network's per-round caches over one image: every round when recording (for the backward
/// pass), else only the last two (a round reads its predecessor's recurrent state).
template <class Round>
class RoundBuffer {
 public:
  /// Starts an image; `max_rounds` rounds are reserved when recording.
  void start(bool record, int max_rounds) {
    record_ = record;
    const size_t need = static_cast<size_t>(record ? std::max(max_rounds, 1) : 2);
    if (rounds_.size() < need) rounds_.resize(need);
  }
  /// The cache of round t (0-based), growing the buffer when a recorded dialog outruns it.
  Round& open(int t) {
    if (record_ && static_cast<size_t>(t) >= rounds_.size()) rounds_.resize(rounds_.size() * 2);
    return (*this)[t];
  }
  Round& operator[](int t) { return rounds_[slot(t)]; }
  const Round& operator[](int t) const { return rounds_[slot(t)]; }

 private:
  size_t slot(int t) const { return static_cast<size_t>(record_ ? t : t % 2); }
  bool record_ = false;
  std::vector<Round> rounds_;
};

/// A question-policy network. One image at a time: begin_image(), then per round
/// forward_target() and forward_reference(), then finish_image() (loss and, when training,
/// gradients added to parameters()).
class PolicyNetwork {
 public:
  virtual ~PolicyNetwork() = default;
  PolicyNetwork(const PolicyNetwork&) = delete;
  PolicyNetwork& operator=(const PolicyNetwork&) = delete;

  const NetConfig& config() const { return config_; }
  const nn::ParameterSet& parameters() const { return params_; }

  virtual void init(Rng& rng) = 0;

  /// Starts an image: K boxes as normalised (x1/W, y1/H, x2/W, y2/H) rows, their centres (any
  /// unit) and C concepts. `record` keeps every round for finish_image(); `max_rounds`
  /// reserves that many rounds. `facts` is required with NetConfig::spatial_inputs.
  virtual void begin_image(const nn::ConstRef& boxes, const nn::ConstRef& centres,
                           int num_concepts, bool record, int max_rounds,
                           const SpatialFacts* facts = nullptr) = 0;

  /// Round t = rounds() + 1: the recurrent step and the target branch (pi, v_target). The
  /// reference branch waits for the chosen target.
  virtual RoundOutputs& forward_target(const RoundInput& in) = 0;
  /// The reference and use branches of the latest round, for the chosen target slot.
  /// Fills rho, p_use, v_reference (nothing when K = 1).
  virtual RoundOutputs& forward_reference(int target_slot) = 0;

  int num_objects() const { return k_; }
  int num_concepts() const { return c_; }
  int rounds() const { return rounds_; }
  virtual const RoundOutputs& round(int t) const = 0;
  virtual RoundOutputs& round(int t) = 0;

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
    const int kc = k_ * c_;
    const double eps = o.epsilon;
    if (backward) begin_backward();
    for (int t = 0; t < rounds_; ++t) {
      RoundOutputs& r = round(t);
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
      if (backward) {
        head_gradients(r, adv.target[t], adv.reference[t], ret[t], o, grad_scale, grads_);
        backward_round(t, grads_);
      }
    }
    if (backward) backward_through_time();
    return loss;
  }

 protected:
  explicit PolicyNetwork(const NetConfig& config) : config_(config) {}

  /// dL/d(every head output) of one round, already scaled by the gradient scale.
  struct HeadGradients {
    Matrix target_scores;     ///< K*C x 1: dL/d(target logits), slot order
    Matrix target_value;      ///< 1 x 1: dL/dV_target
    Matrix use_logit;         ///< 1 x 1: dL/d(use-reference logit)
    Matrix reference_scores;  ///< K-1 x 1: dL/d(reference logits), candidate order
    Matrix reference_value;   ///< 1 x 1: dL/dV_reference
  };

  /// Called before the first backward_round() of finish_image().
  virtual void begin_backward() = 0;
  /// Back-propagates round t's head gradients into the branches (and into what the
  /// recurrent step must carry back).
  virtual void backward_round(int t, const HeadGradients& g) = 0;
  /// BPTT over the image's rounds, after every backward_round().
  virtual void backward_through_time() = 0;

  /// Common start of begin_image(): sizes, checks and the spatial facts.
  void start_image(const nn::ConstRef& boxes, int num_concepts, bool record,
                   const SpatialFacts* facts) {
    k_ = static_cast<int>(boxes.rows());
    c_ = num_concepts;
    record_ = record;
    rounds_ = 0;
    if (k_ < 1 || c_ < 1) throw Error("learned policy: an image needs objects and concepts");
    if (config_.spatial_inputs) {
      if (!facts || facts->extreme.size() != k_ || facts->closest.rows() != k_)
        throw Error("learned policy: spatial inputs need the image's spatial facts");
      facts_.extreme = facts->extreme;
      facts_.closest = facts->closest;
    }
  }

  /// Channel `ch` of slot (k, a) in round `in` (see the file comment); `loc` is K x 2.
  double slot_channel(const RoundInput& in, const Matrix& loc, int k, int a, int ch) const {
    const int slot = k * c_ + a;
    const bool tgt = slot == in.last_target_slot;
    const bool ref = k == in.last_reference;
    switch (ch) {
      case 0: return (*in.entropy)(k, a);
      case 1: return loc(k, 0);
      case 2: return loc(k, 1);
      case 3: return tgt ? 1.0 : 0.0;
      case 4: return ref ? 1.0 : 0.0;
      case 5: return in.last_reference >= 0 ? 1.0 : 0.0;
      case 6: return tgt && in.last_valid ? 1.0 : 0.0;
      case 7: return ref && in.last_valid ? 1.0 : 0.0;
      default: break;
    }
    int extra = kPaperChannels;
    if (config_.spatial_inputs) {
      if (ch == extra) return facts_.extreme(k);
      if (ch == extra + 1) return groundable(in, k);
      extra += kSpatialChannels;
    }
    if (config_.source_input && ch == extra) return (*in.from_vision)(k, a);
    throw Error("learned policy: no input channel " + std::to_string(ch));
  }

  /// Fills r.choosable and r.pi, the softmax of `scores` (K*C x 1) over choosable slots (all
  /// of them when the mask leaves none).
  void target_distribution(const RoundInput& in, const Matrix& scores, RoundOutputs& r) const {
    const int kc = k_ * c_;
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
      if (r.choosable[q]) zmax = std::max(zmax, scores(q, 0));
    r.pi.resize(kc);
    double sum = 0.0;
    for (int q = 0; q < kc; ++q) {
      r.pi(q) = r.choosable[q] ? std::exp(scores(q, 0) - zmax) : 0.0;
      sum += r.pi(q);
    }
    r.pi /= sum;
  }

  /// Fills r.rho, the softmax of `scores` (K-1 x 1).
  static void reference_distribution(const Matrix& scores, RoundOutputs& r) {
    const auto n = scores.rows();
    r.rho.resize(n);
    const double zmax = scores.col(0).maxCoeff();
    for (Eigen::Index i = 0; i < n; ++i) r.rho(i) = std::exp(scores(i, 0) - zmax);
    r.rho /= r.rho.sum();
  }

  /// The end of every forward_target(): the value, pi from the target scores (K*C x 1), the
  /// round's other outputs reset, and the round counted.
  void finish_target(const RoundInput& in, const Matrix& scores, const Matrix& value,
                     RoundOutputs& r) {
    r.v_target = value(0, 0);
    target_distribution(in, scores, r);
    r.has_reference = false;
    r.ref_target_slot = -1;
    r.action = RoundAction{};
    r.reward = 0.0;
    ++rounds_;
  }

  /// The start of every forward_reference(): records the target; false when there is no
  /// other object to refer to (the branch does not run).
  bool start_reference(int target_slot, RoundOutputs& r) const {
    r.ref_target_slot = target_slot;
    r.has_reference = k_ > 1;
    return r.has_reference;
  }

  NetConfig config_;
  nn::ParameterSet params_;
  int k_ = 0, c_ = 0, rounds_ = 0;
  bool record_ = false;
  SpatialFacts facts_;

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

  // d(round loss)/d(head outputs), times `scale`.
  void head_gradients(const RoundOutputs& r, double adv_t, double adv_r, double ret,
                      const LossOptions& o, double scale, HeadGradients& g) const {
    const int kc = k_ * c_;
    const double eps = o.epsilon;
    const RoundAction& act = r.action;
    // Target scores: d(-A log mu)/dz = -A (1-eps) pi_a / mu_a (e_a - pi); entropy:
    // d(-beta H)/dz = beta pi (log pi + H). Masked slots have pi = 0 and get nothing.
    const double pi_a = r.pi(act.slot);
    const double mu_a = (1.0 - eps) * pi_a + eps / r.num_choosable;
    const double coef = -adv_t * (1.0 - eps) * pi_a / mu_a;
    double h_pi = 0.0;
    for (int q = 0; q < kc; ++q)
      if (r.pi(q) > 0.0) h_pi -= r.pi(q) * std::log(r.pi(q));
    g.target_scores.resize(kc, 1);
    for (int q = 0; q < kc; ++q) {
      const double p = r.pi(q);
      double d = coef * ((q == act.slot ? 1.0 : 0.0) - p);
      if (p > 0.0) d += o.entropy_weight * p * (std::log(p) + h_pi);
      g.target_scores(q, 0) = scale * d;
    }
    g.target_value.resize(1, 1);
    g.target_value(0, 0) = scale * o.value_weight * (r.v_target - ret);
    if (!r.has_reference) return;
    const int n = k_ - 1;
    const int kt = act.slot / c_;
    const double p = r.p_use;
    // Use decision: mu(1) = (1-eps) p + eps/2, mu(0) = (1-eps)(1-p) + eps/2; dp/dl = p(1-p).
    const double mu_use = act.use_reference ? (1.0 - eps) * p + eps / 2
                                            : (1.0 - eps) * (1.0 - p) + eps / 2;
    const double dlogmu = (act.use_reference ? 1.0 : -1.0) * (1.0 - eps) * p * (1.0 - p) / mu_use;
    // H_b(sigmoid(l)): dH/dl = -l p (1-p).
    const double dl = -adv_r * dlogmu + o.entropy_weight * r.logit_use * p * (1.0 - p);
    g.use_logit.resize(1, 1);
    g.use_logit(0, 0) = scale * dl;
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
    g.reference_scores.resize(n, 1);
    for (int i = 0; i < n; ++i) {
      const double q = r.rho(i);
      double d = rcoef * ((i == ci ? 1.0 : 0.0) - q);
      if (q > 0.0) d += o.entropy_weight * q * (std::log(q) + h_rho);
      g.reference_scores(i, 0) = scale * d;
    }
    g.reference_value.resize(1, 1);
    g.reference_value(0, 0) = scale * o.value_weight * (r.v_reference - ret);
  }

  HeadGradients grads_;
};

}  // namespace curio::learned
