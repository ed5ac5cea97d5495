// SPDX-License-Identifier: MIT
// curio/engine/results/tables.hpp: Table 1 of the paper from a summary, as Markdown
// (table.md) and LaTeX (table.tex).
#pragma once

#include <string>
#include <vector>

#include <curio/engine/results/summary.hpp>

namespace curio {

/// Table 1's layout: one row per policy; per dataset the columns R@K... and AUC. Recalls in
/// percent with one decimal, AUC with two, as the paper prints them.
/// With `comparisons`, a column's best value carries a dagger when its lead over the
/// runner-up is not significant (Wilcoxon p >= 0.05), with a footnote saying so.
std::string table_markdown(const std::vector<SummaryEntry>& entries,
                           const std::vector<std::string>& policies,
                           const std::vector<std::string>& datasets,
                           const std::vector<int>& recall_at,
                           const std::vector<Comparison>& comparisons = {});
std::string table_latex(const std::vector<SummaryEntry>& entries,
                        const std::vector<std::string>& policies,
                        const std::vector<std::string>& datasets, const std::vector<int>& recall_at,
                        const std::vector<Comparison>& comparisons = {});

}  // namespace curio
