// SPDX-License-Identifier: MIT
// curio/engine/rollout/metrics.hpp: graph-recall metrics of the paper's protocol (section 5.2).
#pragma once

#include <string>
#include <vector>

#include <curio/engine/rollout/rollout.hpp>

namespace curio {

/// The numeric part of one fold-CSV row (what the figures need besides recall).
struct FoldRow {
  int image = 0, num_objects = 0, round = 0;
  bool played = false, one_hop = false;
  int kind = -1;  ///< ReplyKind as int, -1 when not played
  int known_bottom_up = 0, known_top_down = 0, correct_bottom_up = 0, correct_top_down = 0;
};

/// What the metrics need of one fold: recall after rounds 0..T per image, the recognition
/// curve, and every row. Built from an EpisodeLog or read back from a fold's CSV files.
struct FoldCurves {
  std::vector<std::vector<double>> recall;  ///< [image][round 0..T]
  std::vector<RecognitionPoint> recognition;
  std::vector<FoldRow> rows;
  int rounds() const { return recall.empty() ? 0 : static_cast<int>(recall[0].size()) - 1; }
};

/// The log's curves: T + 1 points per image, T the log's own budget.
FoldCurves curves_of(const EpisodeLog& log);

/// Visual recognition (the paper's Figure 4): the share of (object, concept) entries of
/// `images` whose visual argmax is the true state, through the agent's guarded predict.
double recognition_accuracy(const Dataset& data, const std::vector<int>& images,
                            const Agent& agent);

/// R@K of a fold: mean over its images of the recall after round K.
double recall_at(const FoldCurves& fold, int k);
/// Area under the recall-vs-round curve over rounds 0..T (trapezoids), divided by T, so it
/// lies in [0, 1]; mean over images.
double recall_auc(const FoldCurves& fold);
/// The fold's mean recall curve over rounds 0..T.
std::vector<double> mean_curve(const FoldCurves& fold);

/// Mean, sample standard deviation and the half-width of the 95% confidence interval of
/// the mean (Student t with n - 1 degrees of freedom) over folds.
struct Statistic {
  double mean = 0.0, std = 0.0, ci95 = 0.0;
  int n = 0;
};
Statistic statistic(const std::vector<double>& values);

/// Wilcoxon's signed-rank test of paired differences (zeros dropped, tied |d| given their
/// average rank). The two-sided p-value is exact: the distribution of W+ under the null
/// is counted over all 2^n sign patterns of the actual ranks (ties included), by dynamic
/// programming over doubled ranks. n = 0 gives p = 1.
struct SignedRankTest {
  int n = 0;            ///< non-zero differences
  double w_plus = 0.0;  ///< sum of the ranks of the positive differences
  double p_value = 1.0;
};
SignedRankTest wilcoxon_signed_rank(const std::vector<double>& differences);

/// Two-sided 97.5% quantile of Student's t with `dof` degrees of freedom.
double student_t975(int dof);

}  // namespace curio
