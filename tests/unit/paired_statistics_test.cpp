// SPDX-License-Identifier: MIT
// Unit under test: the paired statistics of summary.json (Wilcoxon signed-rank, policy
// comparisons) and the dagger they put on a table's non-significant leads.
#include <gtest/gtest.h>

#include <curio/engine/results/summary.hpp>
#include <curio/engine/results/tables.hpp>
#include <curio/engine/rollout/metrics.hpp>

namespace curio {
namespace {

TEST(WilcoxonSignedRank, HandComputedCase) {
  // |d| ranks: 0.5->1, 1.0->2, 1.5->3, 2.0->4, 2.5->5, 3.0->6; W+ = 3+4+6+5 = 18. Of the
  // 64 sign patterns, 5 have W+ >= 18 (their complements sum to <= 3: {}, {1}, {2}, {3},
  // {1,2}), so the two-sided p is 10/64.
  const SignedRankTest t = wilcoxon_signed_rank({1.5, -0.5, 2.0, 3.0, -1.0, 2.5});
  EXPECT_EQ(t.n, 6);
  EXPECT_DOUBLE_EQ(t.w_plus, 18.0);
  EXPECT_DOUBLE_EQ(t.p_value, 10.0 / 64.0);
}

TEST(WilcoxonSignedRank, ZerosDroppedTiesAveragedAndExtremes) {
  // All 12 folds better: p = 2 / 4096.
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(std::vector<double>(12, 0.1)).p_value, 2.0 / 4096.0);
  // Zeros carry no sign: nothing left, p = 1.
  const SignedRankTest none = wilcoxon_signed_rank({0.0, 0.0});
  EXPECT_EQ(none.n, 0);
  EXPECT_DOUBLE_EQ(none.p_value, 1.0);
  // Ties: |d| = 1, 1, 2 get ranks 1.5, 1.5, 3; W+ = 1.5 + 3 = 4.5 of 6. Sign patterns
  // (8): W+ in {0, 1.5, 1.5, 3, 3, 4.5, 4.5, 6}; P(W+ >= 4.5) = 3/8, P(W+ <= 4.5) = 7/8.
  const SignedRankTest tied = wilcoxon_signed_rank({1.0, -1.0, 2.0, 0.0});
  EXPECT_EQ(tied.n, 3);
  EXPECT_DOUBLE_EQ(tied.w_plus, 4.5);
  EXPECT_DOUBLE_EQ(tied.p_value, 6.0 / 8.0);
  // Symmetric: swapping the roles gives the same p.
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank({-1.5, 0.5, -2.0, -3.0, 1.0, -2.5}).p_value, 10.0 / 64.0);
}

SummaryEntry entry(const std::string& policy, const std::vector<int>& folds,
                   const std::vector<double>& values) {
  SummaryEntry e{policy, "standard", "R@10", statistic(values), 0, folds, values};
  return e;
}

TEST(ComparePolicies, PairsTheFoldsBothHave) {
  const std::vector<SummaryEntry> entries = {
      entry("Random", {0, 1, 2, 3}, {0.5, 0.4, 0.6, 0.5}),
      entry("Ours", {0, 2, 3}, {0.7, 0.5, 0.8}),  // fold 1 failed
  };
  const auto c = compare_policies(entries, {"Random", "Ours"});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].policy, "Ours");
  EXPECT_EQ(c[0].baseline, "Random");
  EXPECT_EQ(c[0].n, 3);
  EXPECT_EQ(c[0].wins, 2);  // fold 2: 0.5 < 0.6
  EXPECT_NEAR(c[0].mean_diff, (0.2 - 0.1 + 0.3) / 3, 1e-12);
  EXPECT_DOUBLE_EQ(c[0].p_value, wilcoxon_signed_rank({0.2, -0.1, 0.3}).p_value);
}

TEST(ComparePolicies, TablesMarkALeadThatIsNotSignificant) {
  const std::vector<SummaryEntry> close = {entry("A", {0, 1, 2}, {0.50, 0.52, 0.49}),
                                           entry("B", {0, 1, 2}, {0.51, 0.50, 0.50})};
  const auto c = compare_policies(close, {"A", "B"});
  const std::string md = table_markdown(close, {"A", "B"}, {"standard"}, {10}, c);
  EXPECT_NE(md.find("50.3 ± "), std::string::npos) << md;
  EXPECT_NE(md.find("†"), std::string::npos) << "3 folds can never give p < 0.05: " << md;
  EXPECT_NE(table_latex(close, {"A", "B"}, {"standard"}, {10}, c).find("$^\\dagger$"),
            std::string::npos);
  std::vector<double> lo(12), hi(12);
  std::vector<int> folds(12);
  for (int f = 0; f < 12; ++f) folds[f] = f, lo[f] = 0.3 + 0.01 * f, hi[f] = 0.6 + 0.01 * f;
  const std::vector<SummaryEntry> clear = {entry("A", folds, lo), entry("B", folds, hi)};
  const std::string md2 =
      table_markdown(clear, {"A", "B"}, {"standard"}, {10}, compare_policies(clear, {"A", "B"}));
  const size_t row = md2.find("| B |");
  ASSERT_NE(row, std::string::npos) << md2;
  const std::string b_row = md2.substr(row, md2.find('\n', row) - row);
  EXPECT_EQ(b_row.find("†"), std::string::npos)
      << "a lead in 12 of 12 folds is significant (p = 2/4096): " << b_row;
}

}  // namespace
}  // namespace curio
