// SPDX-License-Identifier: MIT
// curio/engine/config/metric.hpp: the metrics a run reports, and their names in summary.json,
// the tables, the report and sweeps: R@K, AUC and VR@final of a policy, and the question
// bound's versions of R@K and AUC ("bound R@50", "blind bound AUC", "share R@50").
#pragma once

#include <optional>
#include <string>

namespace curio {

struct Metric {
  enum class Kind { recall, auc, recognition };  ///< R@K, AUC, VR@final
  enum class Of { policy, bound, blind_bound, share };
  Kind kind = Kind::recall;
  int k = 0;           ///< R@K's K
  Of of = Of::policy;  ///< the policy's own, the bound's, the blind bound's, or its share

  static Metric recall_at(int k) { return {Kind::recall, k, Of::policy}; }
  static Metric auc() { return {Kind::auc, 0, Of::policy}; }
  static Metric recognition() { return {Kind::recognition, 0, Of::policy}; }
  /// The same metric of the question bound (docs/semantics.md, "The question bound").
  Metric of_bound(bool blind) const { return {kind, k, blind ? Of::blind_bound : Of::bound}; }
  /// R@K over the bound's R@K, per fold.
  Metric share() const { return {kind, k, Of::share}; }

  bool is_auc() const { return kind == Kind::auc; }
  /// A metric of the bound or a share of it: comparisons and the policy rows skip them.
  bool about_bound() const { return of != Of::policy; }

  /// "R@50", "AUC", "VR@final", "bound R@50", "blind bound AUC", "share R@50".
  std::string name() const;
  /// The metric `name` names; nullopt for any other text.
  static std::optional<Metric> parse(const std::string& name);

  bool operator==(const Metric& o) const { return kind == o.kind && k == o.k && of == o.of; }
};

}  // namespace curio
