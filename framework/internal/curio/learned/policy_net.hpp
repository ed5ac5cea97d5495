// SPDX-License-Identifier: MIT
// The base of every network of the learned policy: one image at a time, per round a forward
// step of the target branch and of the reference branch, then the dialog's A2C loss
// (a2c_loss.hpp) back-propagated. Each architecture (curio_net.hpp, paper_net.hpp) only
// says how scores come from inputs (policy_io.hpp) and how their gradients flow back.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>
#include <curio/nn/mlp.hpp>
#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

#include "a2c_loss.hpp"
#include "policy_io.hpp"

namespace curio::learned {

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
  /// Sets the last layer (weights and bias) of the value heads to zero, so that V = 0 at the
  /// start: a random value head's first errors are large, and the first updates then move
  /// the shared layers by the value loss alone.
  virtual void zero_value_outputs() = 0;
  /// The same for the policy's heads (target scores, reference scores, use logit): the
  /// untrained policy is uniform over the choosable slots and asks one-hop with p = 1/2,
  /// where random heads prefer one kind of question by the seed's luck
  /// (docs/learned_policy.md, "Seeds that stall").
  virtual void zero_policy_outputs() = 0;

 protected:
  static void zero_last_layers(std::initializer_list<nn::Mlp*> heads) {
    for (nn::Mlp* m : heads) {
      nn::Linear& last = m->layer(m->num_layers() - 1);
      last.weight().value.setZero();
      last.bias().value.setZero();
    }
  }

 public:
  /// Starts an image: K boxes as normalised (x1/W, y1/H, x2/W, y2/H) rows, their centres (any
  /// unit) and C concepts. `record` keeps every round for finish_image(); `max_rounds`
  /// reserves that many rounds. `facts` is required with NetConfig::spatial_inputs.
  virtual void begin_image(const nn::ConstRef& boxes, const nn::ConstRef& centres, int num_concepts,
                           bool record, int max_rounds, const SpatialFacts* facts = nullptr) = 0;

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
    if (backward) begin_backward();
    for (int t = 0; t < rounds_; ++t) {
      RoundOutputs& r = round(t);
      ++loss.rounds;
      loss.ret += ret[t];
      loss.advantage += adv.target[t];
      const LossTerms tl = target_loss(r, adv.target[t], ret[t], o, kc);
      loss.policy += tl.policy;
      loss.entropy += tl.entropy;
      loss.value += tl.value;
      loss.total += tl.total;
      if (r.has_reference) {
        const LossTerms rl = reference_loss(r, adv.reference[t], ret[t], o, k_, c_);
        loss.policy += rl.policy;
        loss.entropy += rl.entropy;
        loss.value += rl.value;
        loss.total += rl.total;
      }
      if (backward) {
        head_gradients(r, adv.target[t], adv.reference[t], ret[t], o, grad_scale, k_, c_, grads_);
        backward_round(t, grads_);
      }
    }
    if (backward) backward_through_time();
    return loss;
  }

 protected:
  explicit PolicyNetwork(const NetConfig& config) : config_(config) {}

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

  HeadGradients grads_;
};

}  // namespace curio::learned
