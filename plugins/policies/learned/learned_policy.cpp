// SPDX-License-Identifier: MIT
// The `learned` question policy plug-in: the paper's agent (sections 3.2-3.3, Algorithm 2), a
// PolicyNetwork (curio's or the paper's: curio/learned/learned_net.hpp) that asks, trained by
// advantage actor-critic across episodes. This file is the policy: its params, how it acts
// and how it learns. The networks and what they see of a dialog (network_view.hpp), the A2C
// loss, the checkpoint format and the batch messages are the curio_learned library's
// (framework/internal/curio/learned/). A learning policy of your own can start from a copy of
// this folder inside the tree (plugins/ builds every folder with a CMakeLists.txt; curio_learned
// is internal, so not installed for out-of-tree plug-ins).
//
// Acting: per round one LSTM step and the target branch give pi over the K x |A| slots; the
// reference branch, run for the chosen target, gives rho over the other objects and the
// use-reference probability. In training the behaviour policy is the epsilon mixture
// mu = (1 - epsilon) pi + epsilon uniform (the paper's epsilon = 0.1 exploration); its
// log-probability is what the update differentiates, so the update is on-policy. At test
// (EpisodeInfo::training false) every choice is the argmax (use a reference when p >= 1/2).
//
// Learning: after each image's dialog, the loss of its rounds is back-propagated through
// time and the gradients are summed; end_episode() scales them by 1 / (rounds played),
// clips their global norm and takes one Adam step. The parameters are fixed within an
// episode, so this equals one update on the whole episode's loss, in bounded memory.
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <curio/io/bounded_read.hpp>
#include <curio/learned/checkpoint.hpp>
#include <curio/learned/gradient_message.hpp>
#include <curio/learned/learned_net.hpp>
#include <curio/learned/network_view.hpp>
#include <curio/nn/adam.hpp>
#include <curio/nn/sampling.hpp>
#include <curio/param_table.hpp>
#include <curio/plugin.hpp>
#include <curio/policy.hpp>
#include <curio/policy_util.hpp>

namespace curio::learned {
namespace {

class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy() {
    params_
        .path("checkpoint", &checkpoint_,
              "policy checkpoint to start from (curio-train's policy_training.checkpoint); empty "
              "needs random_init: true")
        .boolean("random_init", &random_init_,
                 "start from random weights when no checkpoint is given (what curio-train does); "
                 "without it a missing checkpoint is an error, never a silent untrained policy")
        .number("learning_rate", &learning_rate_, "Adam step size per episode", 0, 1)
        .number("gamma", &loss_.gamma,
                "discount of rewards within a dialog (0.99 learns far slower: see docs)", 0, 1)
        .number("entropy_weight", &loss_.entropy_weight, "weight of the entropy bonus", 0)
        .number("value_weight", &loss_.value_weight, "weight of the value loss", 0)
        .number("epsilon", &loss_.epsilon, "uniform exploration share in training", 0, 1)
        .choice("architecture", &net_config_.architecture,
                "curio (per-slot LSTM, self-weighted normalised convolutions) | paper (the paper "
                "appendix's network exactly; docs/learned_policy.md)",
                {{"curio", Architecture::kCurio}, {"paper", Architecture::kPaper}})
        .boolean("self_weight", &net_config_.self_weight,
                 "architecture: paper only: add W_s z_i to every graph convolution (against "
                 "over-smoothing; false is the paper exactly)")
        .integer("concepts", &net_config_.concepts,
                 "concepts per object the paper network is built for (architecture: paper only)", 1,
                 64)
        .integer("hidden", &net_config_.hidden,
                 "LSTM units per object at 4 concepts (hidden / 4 per concept slot)", 4, 4096)
        .choice("mask", &net_config_.mask,
                "one-hot entries that cannot be targets: all | answered (beliefs from the visual "
                "system stay choosable) | none (the network must learn to avoid them)",
                {{"all", Mask::kAll}, {"answered", Mask::kAnswered}, {"none", Mask::kNone}})
        .boolean("source_input", &net_config_.source_input,
                 "add a channel: the entry is one-hot from the visual system, not from an answer")
        .boolean("spatial_inputs", &net_config_.spatial_inputs,
                 "add the boxes' P and L facts to the paper's 8 input channels (false: paper only)")
        .choice("reward", &reward_per_entry_,
                "reward unit: entries (S_t - S_{t-1} times K x |A|) | recall (S_t - S_{t-1})",
                {{"entries", true}, {"recall", false}})
        .number("grad_clip", &grad_clip_,
                "clip the episode gradient's global norm to this (0: no clipping)", 0)
        .choice("output_init", &output_init_,
                "the heads' last layers at the start of training: random (drawn like every "
                "layer) | zero_value (the value heads' at zero: V = 0) | zero (every head's at "
                "zero: V = 0, a uniform policy, one-hop with p = 1/2; docs/learned_policy.md, "
                "seeds that stall)",
                {{"random", OutputInit::random},
                 {"zero_value", OutputInit::zero_value},
                 {"zero", OutputInit::zero}})
        .boolean("skip_refused", &skip_refused_,
                 "greedy play (evaluation) passes over questions the Oracle refused before on "
                 "this image, in the network's order of preference (training samples and is "
                 "unchanged)")
        .number("verify_below", &verify_below_,
                "greedy play (evaluation): before the question about the last unknown entry "
                "(which ends an all_known dialog), and after it under all_confirmed, ask about "
                "the visual system's unconfirmed one-hot beliefs whose confidence is below this, "
                "least confident first, while rounds are left (0: never; training is unchanged; "
                "docs/learned_policy.md)",
                0, 1);
  }

  std::vector<ParamSpec> param_specs() const override { return params_.specs(); }

  void configure(const PluginConfig& config) override {
    params_.configure(config);
    // What a closed range cannot say.
    if (net_config_.hidden % 4 != 0) throw config.error("hidden", "must be a multiple of 4");
    if (!(loss_.epsilon < 1)) throw config.error("epsilon", "must lie in [0, 1)");
    if (!(learning_rate_ > 0)) throw config.error("learning_rate", "must lie in (0, 1]");
    state_ = initial_state(net_config_, config.seed);
    if (output_init_ != OutputInit::random) state_.net->zero_value_outputs();
    if (output_init_ == OutputInit::zero) state_.net->zero_policy_outputs();
    if (checkpoint_.empty() && !random_init_)
      throw config.error(
          "checkpoint",
          "no checkpoint given: name one (e.g. experiments/checkpoints/learned.ckpt) "
          "or set random_init: true for an untrained policy (to train it)");
    if (!checkpoint_.empty()) {
      try {
        // A FIFO or /dev/zero named as the checkpoint would be read for ever.
        load_state(
            read_regular_file(checkpoint_, kMaxCheckpointBytes, "checkpoint", "a checkpoint"));
      } catch (const Error& e) {
        throw config.error("checkpoint", e.what());
      }
    }
  }

  void begin_episode(const EpisodeInfo& episode) override {
    training_ = episode.training;
    defer_ = episode.training && episode.defer_update;
    image_open_ = false;
    state_.net->parameters().zero_grad();
    episode_ = EpisodeSums{};
    update_.clear();
  }

  void begin_image(int num_objects, int num_concepts) override {
    finish_image();
    refused_.clear();
    verified_.clear();
    objects_ = num_objects;
    concepts_ = num_concepts;
    image_open_ = false;  // the network starts at the first choose(), which has the boxes
  }

  QuestionChoice choose(const RoundState& s, Rng& rng) override {
    if (!image_open_) open_image(s);
    RoundOutputs& r = view_.forward_target(*state_.net, *s.memory);
    RoundAction act;
    if (training_) {
      act = behaviour_action(r, rng);
    } else if (!(verify_below_ > 0 && vision_to_verify(s, r, act)) &&
               !(skip_refused_ && refused_.size() > 0 && unrefused_greedy(s, r, act))) {
      act = greedy_action(*state_.net, r, objects_, concepts_);
    }
    r.action = act;
    return {act.slot / concepts_, act.slot % concepts_, act.reference};
  }

  void observe(const RoundOutcome& outcome) override {
    RoundOutputs& r = state_.net->round(state_.net->rounds() - 1);
    r.reward = outcome.reward * (reward_per_entry_ ? objects_ * concepts_ : 1.0);
    view_.observe(r.action, outcome.answer != nullptr && outcome.answer->valid());
    refused_.observe(outcome);
    if (outcome.dialog_over) finish_image();
  }

  void end_episode() override {
    finish_image();
    if (!training_ || episode_.rounds == 0) return;
    const nn::ParameterSet& p = state_.net->parameters();
    const double scale = 1.0 / episode_.rounds;
    for (nn::Parameter* q : p) q->grad *= scale;
    const double n = episode_.rounds;
    const double norm = gradient_norm();
    stats_ = {
        {"policy_entropy", episode_.target_entropy / n}, {"value_loss", episode_.loss.value / n},
        {"mean_advantage", episode_.loss.advantage / n}, {"mean_return", episode_.loss.ret / n},
        {"one_hop_share", episode_.one_hop / n},         {"grad_norm", norm}};
    if (defer_) {
      update_ = encode_gradient(p);
      p.zero_grad();
      return;
    }
    step(norm);
  }

  std::string take_update() override { return std::move(update_); }

  // The batch's gradient is the mean of its episodes' (each already the mean over its
  // rounds), summed in the order given and starting from the first, so that a batch of one
  // takes exactly the step end_episode() takes without deferring.
  void apply_updates(const std::vector<std::string>& updates) override {
    if (updates.empty()) return;
    const nn::ParameterSet& p = state_.net->parameters();
    for (const std::string& u : updates) check_gradient(p, u);  // all, before touching any
    for (size_t u = 0; u < updates.size(); ++u) add_gradient(p, updates[u], u == 0);
    if (updates.size() > 1) {
      const double scale = 1.0 / static_cast<double>(updates.size());
      for (nn::Parameter* q : p) q->grad *= scale;
    }
    step(gradient_norm());
  }

  std::vector<std::pair<std::string, double>> training_stats() const override { return stats_; }
  PolicyTraits traits() const override { return {true, true, true}; }

  std::string save_state() const override { return save_checkpoint(state_); }
  void load_state(const std::string& bytes) override { load_checkpoint(bytes, state_); }

 private:
  enum class OutputInit { random, zero_value, zero };
  // The loss's defaults but the discount: 0.5 (0.99 learns far slower; docs/learned_policy.md).
  static LossOptions default_loss() {
    LossOptions l;
    l.gamma = 0.5;
    return l;
  }
  struct EpisodeSums {
    ImageLoss loss;
    double target_entropy = 0.0, one_hop = 0.0;
    int rounds = 0;
  };

  double gradient_norm() const {
    double norm2 = 0.0;
    for (const nn::Parameter* q : state_.net->parameters()) norm2 += q->grad.squaredNorm();
    return std::sqrt(norm2);
  }

  // One optimiser step on the gradients held, whose global norm is `norm`: clipping, then Adam.
  void step(double norm) {
    const nn::ParameterSet& p = state_.net->parameters();
    grad_norm_ = norm;
    if (grad_clip_ > 0 && grad_norm_ > grad_clip_)
      for (nn::Parameter* q : p) q->grad *= grad_clip_ / grad_norm_;
    state_.adam.step(p, learning_rate_);
    p.zero_grad();
    ++state_.updates;
  }

  void open_image(const RoundState& s) {
    view_.begin_image(*state_.net, s, training_);
    objects_ = view_.objects();
    concepts_ = view_.concepts();
    image_open_ = true;
  }

  // Training: an action of the behaviour policy mu, pi mixed with epsilon uniform at each
  // draw (target slot, whether to use a reference, which one).
  RoundAction behaviour_action(RoundOutputs& r, Rng& rng) {
    const double eps = loss_.epsilon;
    RoundAction act;
    if (eps > 0 && rng.uniform() < eps) {
      int pick = rng.below(r.num_choosable);
      for (int q = 0; q < static_cast<int>(r.choosable.size()); ++q)
        if (r.choosable[q] && pick-- == 0) {
          act.slot = q;
          break;
        }
    } else {
      act.slot = nn::sample_categorical(r.pi, rng);
    }
    if (objects_ > 1) {
      state_.net->forward_reference(act.slot);
      if (eps > 0 && rng.uniform() < eps) {
        act.use_reference = rng.uniform() < 0.5;
      } else {
        act.use_reference = nn::sample_bernoulli(r.p_use, rng);
      }
      if (act.use_reference) {
        const int ci = eps > 0 && rng.uniform() < eps ? rng.below(objects_ - 1)
                                                      : nn::sample_categorical(r.rho, rng);
        act.reference = PolicyNetwork::candidate_object(ci, act.slot / concepts_);
      }
    }
    return act;
  }

  // The greedy action among the questions not refused on this image: slots by decreasing
  // pi, each worded first as the network prefers (a reference or none; references by
  // decreasing rho), then the other ways. A greedy policy otherwise repeats a refused
  // question, since a refusal hardly changes its inputs. False when every way is refused
  // (the caller then plays plain greedy).
  bool unrefused_greedy(const RoundState& s, RoundOutputs& r, RoundAction& act) {
    slot_order_.clear();
    for (int q = 0; q < static_cast<int>(r.choosable.size()); ++q)
      if (r.choosable[q]) slot_order_.push_back(q);
    std::stable_sort(slot_order_.begin(), slot_order_.end(),
                     [&](int x, int y) { return r.pi(x) > r.pi(y); });
    for (const int q : slot_order_)
      if (unrefused_wording(s, r, q, act)) return true;
    return false;
  }

  // Slot q worded first as the network prefers (a reference or none; references by
  // decreasing rho), then the other ways, skipping what the Oracle refused on this image.
  // False when every way is refused.
  bool unrefused_wording(const RoundState& s, RoundOutputs& r, int q, RoundAction& act) {
    const int target = q / concepts_, a = q % concepts_;
    const auto take = [&](int reference) {
      if (refused_.refused(s, QuestionChoice{target, a, reference})) return false;
      act = {q, reference >= 0, reference};
      return true;
    };
    const bool prefer_reference = objects_ > 1 && state_.net->forward_reference(q).p_use >= 0.5;
    if (!prefer_reference && take(-1)) return true;
    ref_order_.clear();
    for (int i = 0; objects_ > 1 && i < objects_ - 1; ++i) ref_order_.push_back(i);
    std::stable_sort(ref_order_.begin(), ref_order_.end(),
                     [&](int x, int y) { return r.rho(x) > r.rho(y); });
    for (const int i : ref_order_)
      if (take(PolicyNetwork::candidate_object(i, target))) return true;
    return prefer_reference && take(-1);
  }

  // verify_below: f_v's one-hot beliefs are "known" and never asked, yet some are wrong,
  // and an all_known dialog ends at the last unknown entry with rounds to spare. While one
  // unknown entry (or none) is left and a round can be spared for it, the least confident
  // unconfirmed belief of f_v under verify_below is asked instead, in a wording not refused
  // on this image.
  bool vision_to_verify(const RoundState& s, RoundOutputs& r, RoundAction& act) {
    if (s.visual == nullptr || s.visual->num_objects() != objects_ ||
        s.visual->num_concepts() != concepts_)
      return false;
    int unknown = 0;
    for (int k = 0; k < objects_; ++k)
      for (int a = 0; a < concepts_; ++a) unknown += view_.entropy()(k, a) > 0.0 ? 1 : 0;
    const int rounds_left = s.budget - s.round + 1;  // this one included
    if (unknown > 1 || rounds_left <= unknown) return false;
    const GraphMemory& m = *s.memory;
    for (;;) {
      int best = -1;
      double best_confidence = 2.0;
      for (int k = 0; k < objects_; ++k)
        for (int a = 0; a < concepts_; ++a) {
          const int q = k * concepts_ + a;
          if (m.source(k, a) != BeliefSource::bottom_up || verified_.count(q)) continue;
          const double confidence = s.visual->concept_matrix(a).row(k).maxCoeff();
          if (confidence < verify_below_ && confidence < best_confidence)
            best = q, best_confidence = confidence;
        }
      if (best < 0) return false;
      verified_.insert(best);  // asked once: an answer about another object does not repeat it
      if (unrefused_wording(s, r, best, act)) return true;
    }
  }

  // Back-propagates the open image's dialog (training) and closes it.
  void finish_image() {
    if (!image_open_) return;
    image_open_ = false;
    if (!training_ || state_.net->rounds() == 0) return;
    const ImageLoss l = state_.net->finish_image(loss_, true);
    episode_.loss.total += l.total;
    episode_.loss.value += l.value;
    episode_.loss.advantage += l.advantage;
    episode_.loss.ret += l.ret;
    episode_.rounds += l.rounds;
    for (int t = 0; t < state_.net->rounds(); ++t) {
      const RoundOutputs& r = state_.net->round(t);
      for (int q = 0; q < r.pi.size(); ++q)
        if (r.pi(q) > 0) episode_.target_entropy -= r.pi(q) * std::log(r.pi(q));
      episode_.one_hop += r.action.use_reference ? 1.0 : 0.0;
    }
  }

  // The params (ParamTable: each default is its member's initial value).
  std::string checkpoint_;
  bool random_init_ = false;
  NetConfig net_config_;
  LossOptions loss_ = default_loss();
  double learning_rate_ = 0.003, grad_clip_ = 5.0;
  bool reward_per_entry_ = true, skip_refused_ = false;
  OutputInit output_init_ = OutputInit::random;
  double verify_below_ = 0.0;
  ParamTable params_;  // after the members it sets

  TrainedState state_;  // the network, Adam, the updates taken
  double grad_norm_ = 0.0;
  RefusedQuestions refused_;
  std::vector<int> slot_order_, ref_order_;
  std::set<int> verified_;  ///< slots verify_below asked about on this image

  bool training_ = false, defer_ = false, image_open_ = false;
  std::string update_;  ///< the deferred episode's gradient, until take_update()
  int objects_ = 0, concepts_ = 0;
  NetworkView view_;  // the network's inputs, from the boxes and the memory
  EpisodeSums episode_;
  std::vector<std::pair<std::string, double>> stats_;
};

}  // namespace
}  // namespace curio::learned

CURIO_REGISTER_POLICY(curio::learned::LearnedPolicy, "learned", "1.0.0",
                      "LSTM + graph-convolution actor-critic trained by A2C (the paper's policy)")
