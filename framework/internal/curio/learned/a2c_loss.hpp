// SPDX-License-Identifier: MIT
// The advantage actor-critic loss of one round of the learned policy, and its gradient at
// the heads' outputs (docs/learned_policy.md, "The A2C update"). The behaviour policy is
// the epsilon mixture mu = (1 - eps) pi + eps uniform, for the target, the use decision and
// the reference alike; advantages are held constant (detached).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "policy_io.hpp"

namespace curio::learned {

/// Loss weights of the advantage actor-critic update.
struct LossOptions {
  double gamma = 0.99;           ///< discount of the within-dialog return
  double value_weight = 0.5;     ///< c_v in c_v/2 (V - R)^2
  double entropy_weight = 0.01;  ///< beta, on H(target) + H(use) + H(reference)
  double epsilon = 0.1;          ///< uniform share of the behaviour policy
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

/// One round's share of the loss: the target part, or the reference-and-use part.
struct LossTerms {
  double policy = 0.0, entropy = 0.0, value = 0.0;
  double total = 0.0;  ///< policy - entropy_weight * entropy + value_weight * value
};

/// -A log mu(slot) - beta H(pi) + c_v/2 (V_target - R)^2 of round r (K x C = kc slots).
inline LossTerms target_loss(const RoundOutputs& r, double adv, double ret, const LossOptions& o,
                             int kc) {
  const double eps = o.epsilon;
  const double pi_a = r.pi(r.action.slot);
  const double mu_a = (1.0 - eps) * pi_a + eps / r.num_choosable;
  double h_pi = 0.0;
  for (int q = 0; q < kc; ++q)
    if (r.pi(q) > 0.0) h_pi -= r.pi(q) * std::log(r.pi(q));
  const double dv_t = r.v_target - ret;
  LossTerms l;
  l.policy = -adv * detail::clamp_log(mu_a);
  l.entropy = h_pi;
  l.value = 0.5 * dv_t * dv_t;
  l.total =
      -adv * detail::clamp_log(mu_a) - o.entropy_weight * h_pi + o.value_weight * 0.5 * dv_t * dv_t;
  return l;
}

/// -A [log mu(use) + use log mu(reference)] - beta [H_b(p_use) + H(rho)]
/// + c_v/2 (V_reference - R)^2 of round r, which ran its reference branch (K > 1).
inline LossTerms reference_loss(const RoundOutputs& r, double adv, double ret, const LossOptions& o,
                                int k, int c) {
  const double eps = o.epsilon;
  const RoundAction& act = r.action;
  const double p = r.p_use;
  const double mu_use =
      act.use_reference ? (1.0 - eps) * p + eps / 2 : (1.0 - eps) * (1.0 - p) + eps / 2;
  const double ent_use =
      -(p > 0 ? p * std::log(p) : 0.0) - (p < 1 ? (1 - p) * std::log(1 - p) : 0.0);
  double h_rho = 0.0;
  for (int i = 0; i < k - 1; ++i)
    if (r.rho(i) > 0.0) h_rho -= r.rho(i) * std::log(r.rho(i));
  double lp = detail::clamp_log(mu_use);
  if (act.use_reference) {
    const int ci = act.reference < act.slot / c ? act.reference : act.reference - 1;
    const double mu_r = (1.0 - eps) * r.rho(ci) + eps / (k - 1);
    lp += detail::clamp_log(mu_r);
  }
  const double dv_r = r.v_reference - ret;
  LossTerms l;
  l.policy = -adv * lp;
  l.entropy = ent_use + h_rho;
  l.value = 0.5 * dv_r * dv_r;
  l.total = -adv * lp - o.entropy_weight * (ent_use + h_rho) + o.value_weight * 0.5 * dv_r * dv_r;
  return l;
}

/// dL/d(every head output) of one round, already scaled by the gradient scale.
struct HeadGradients {
  Matrix target_scores;     ///< K*C x 1: dL/d(target logits), slot order
  Matrix target_value;      ///< 1 x 1: dL/dV_target
  Matrix use_logit;         ///< 1 x 1: dL/d(use-reference logit)
  Matrix reference_scores;  ///< K-1 x 1: dL/d(reference logits), candidate order
  Matrix reference_value;   ///< 1 x 1: dL/dV_reference
};

/// d(round loss)/d(head outputs) of one round of an image with K objects and C concepts,
/// times `scale`.
inline void head_gradients(const RoundOutputs& r, double adv_t, double adv_r, double ret,
                           const LossOptions& o, double scale, int k_, int c_, HeadGradients& g) {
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
  const double mu_use =
      act.use_reference ? (1.0 - eps) * p + eps / 2 : (1.0 - eps) * (1.0 - p) + eps / 2;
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

}  // namespace curio::learned
