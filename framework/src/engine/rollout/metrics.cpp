// SPDX-License-Identifier: MIT
// Recall metrics and fold statistics (curio/engine/rollout/metrics.hpp).
#include <curio/engine/rollout/metrics.hpp>

#include <algorithm>
#include <cmath>

namespace curio {

double recognition_accuracy(const Dataset& data, const std::vector<int>& images,
                            const Agent& agent) {
  long hit = 0, total = 0;
  VisualGraph predicted;
  const int concepts = data.schema->num_concepts();
  for (int index : images) {
    const Scene& truth = data.scenes[static_cast<size_t>(index)];
    agent.predict(data.view.images[static_cast<size_t>(index)], concepts, predicted);
    for (int k = 0; k < truth.num_objects(); ++k)
      for (int a = 0; a < concepts; ++a) {
        hit += predicted.argmax(k, a) ==
               truth.objects[static_cast<size_t>(k)].states[static_cast<size_t>(a)];
        ++total;
      }
  }
  return total ? static_cast<double>(hit) / static_cast<double>(total) : 0.0;
}

FoldCurves curves_of(const EpisodeLog& log) {
  FoldCurves f;
  const size_t per_image = static_cast<size_t>(log.budget) + 1;
  for (size_t i = 0; i + per_image <= log.rounds.size(); i += per_image) {
    std::vector<double> r(per_image);
    for (size_t t = 0; t < per_image; ++t) r[t] = log.rounds[i + t].recall;
    f.recall.push_back(std::move(r));
  }
  f.recognition = log.recognition;
  for (const auto& r : log.rounds) {
    FoldRow row;
    row.image = r.image;
    row.num_objects = r.num_objects;
    row.round = r.round;
    row.played = r.played;
    row.one_hop = r.played && r.choice.one_hop();
    row.kind = r.played ? static_cast<int>(r.kind) : -1;
    row.known_bottom_up = r.known_bottom_up;
    row.known_top_down = r.known_top_down;
    row.correct_bottom_up = r.correct_bottom_up;
    row.correct_top_down = r.correct_top_down;
    f.rows.push_back(row);
  }
  return f;
}

double recall_at(const FoldCurves& fold, int k) {
  if (fold.recall.empty()) return 0.0;
  double s = 0.0;
  for (const auto& r : fold.recall) s += r[std::min<size_t>(k, r.size() - 1)];
  return s / static_cast<double>(fold.recall.size());
}

double recall_auc(const FoldCurves& fold) {
  if (fold.recall.empty() || fold.rounds() == 0) return 0.0;
  double s = 0.0;
  for (const auto& r : fold.recall) {
    double area = 0.0;
    for (size_t t = 1; t < r.size(); ++t) area += 0.5 * (r[t - 1] + r[t]);
    s += area / static_cast<double>(r.size() - 1);
  }
  return s / static_cast<double>(fold.recall.size());
}

std::vector<double> mean_curve(const FoldCurves& fold) {
  std::vector<double> c(fold.rounds() + 1, 0.0);
  for (const auto& r : fold.recall)
    for (size_t t = 0; t < c.size(); ++t) c[t] += r[t];
  for (double& v : c) v /= fold.recall.empty() ? 1.0 : static_cast<double>(fold.recall.size());
  return c;
}

double student_t975(int dof) {
  static const double table[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                                 2.306, 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                                 2.120, 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                                 2.064, 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 0) return 0.0;
  if (dof <= 30) return table[dof];
  return 1.959964 + 2.4 / dof;  // close to the true quantile for dof > 30
}

Statistic statistic(const std::vector<double>& values) {
  Statistic s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  for (double v : values) s.mean += v;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
    s.ci95 = student_t975(s.n - 1) * s.std / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

SignedRankTest wilcoxon_signed_rank(const std::vector<double>& differences) {
  std::vector<double> d;
  for (double x : differences)
    if (x != 0.0) d.push_back(x);
  SignedRankTest t;
  t.n = static_cast<int>(d.size());
  if (d.empty()) return t;
  std::vector<size_t> order(d.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  // Doubled ranks are integers even for ties (average of ranks i+1..j is (i+1+j)/2).
  std::vector<int> rank2(d.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    for (size_t k = i; k <= j; ++k) rank2[order[k]] = static_cast<int>(i + 1 + j + 1);
    i = j + 1;
  }
  int total = 0, w2 = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    total += rank2[i];
    if (d[i] > 0) w2 += rank2[i];
  }
  // count[s]: sign patterns whose positive doubled ranks sum to s (as probabilities, so
  // that large n does not overflow).
  std::vector<double> count(static_cast<size_t>(total) + 1, 0.0);
  count[0] = 1.0;
  for (int r : rank2) {
    for (int s2 = total; s2 >= r; --s2) count[s2] = 0.5 * count[s2] + 0.5 * count[s2 - r];
    for (int s2 = r - 1; s2 >= 0; --s2) count[s2] *= 0.5;
  }
  double lower = 0.0, upper = 0.0;
  for (int s2 = 0; s2 <= total; ++s2) {
    if (s2 <= w2) lower += count[s2];
    if (s2 >= w2) upper += count[s2];
  }
  t.w_plus = w2 / 2.0;
  t.p_value = std::min(1.0, 2.0 * std::min(lower, upper));
  return t;
}

}  // namespace curio
