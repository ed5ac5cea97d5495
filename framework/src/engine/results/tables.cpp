// SPDX-License-Identifier: MIT
// Table 1 from a summary (curio/engine/results/tables.hpp).
#include <curio/engine/results/tables.hpp>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/results/text_escape.hpp>
#include <curio/io/number_text.hpp>

namespace curio {
namespace {

const std::string kAuc = Metric::auc().name();

}  // namespace

std::string table_markdown(const std::vector<SummaryEntry>& entries,
                           const std::vector<std::string>& policies,
                           const std::vector<std::string>& datasets,
                           const std::vector<int>& recall_at,
                           const std::vector<Comparison>& comparisons) {
  std::string head = "| Model |", rule = "| --- |";
  for (const auto& d : datasets) {
    for (int k : recall_at)
      head += " " + markdown_cell(d) + " " + Metric::recall_at(k).name() + " |", rule += " ---: |";
    head += " " + markdown_cell(d) + " AUC |", rule += " ---: |";
  }
  std::string s = head + "\n" + rule + "\n";
  for (const auto& p : policies) {
    s += "| " + markdown_cell(p) + " |";
    for (const auto& d : datasets) {
      for (int k : recall_at) {
        const std::string m = Metric::recall_at(k).name();
        const Statistic* st = find_statistic(entries, p, d, m);
        s += st ? " " + format_fixed(100 * st->mean, 1) + " ± " + format_fixed(100 * st->ci95, 1) +
                      lead_mark(entries, comparisons, policies, p, d, m) + " |"
                : " – |";
      }
      const Statistic* st = find_statistic(entries, p, d, kAuc);
      s += st ? " " + format_fixed(st->mean, 2) +
                    lead_mark(entries, comparisons, policies, p, d, kAuc) + " |"
              : " – |";
    }
    s += "\n";
  }
  const bool bounded = has_bound(entries);
  if (bounded)
    for (const bool blind : {false, true}) {
      s += std::string("| ") + (blind ? "Question bound (blind)" : "Question bound") + " |";
      for (const auto& d : datasets) {
        for (int k : recall_at) {
          const Statistic* st =
              question_bound_cell(entries, policies, d, Metric::recall_at(k).name(), blind);
          s += st ? " " + format_fixed(100 * st->mean, 1) + " ± " +
                        format_fixed(100 * st->ci95, 1) + " |"
                  : " – |";
        }
        const Statistic* st = question_bound_cell(entries, policies, d, kAuc, blind);
        s += st ? " " + format_fixed(st->mean, 2) + " |" : " – |";
      }
      s += "\n";
    }
  int n = 0;
  for (const auto& e : entries) n = std::max(n, e.stat.n);
  s += "\nRecall in percent (mean ± 95% CI over " + std::to_string(n) +
       " folds); AUC of recall over rounds 0..T, normalised to [0, 1].\n";
  if (bounded)
    s += "Question bound: the highest recall any sequence of questions can reach with curio's "
         "composer and Oracle, from the round-0 memories of the row whose bound is highest; "
         "blind: from uniform memories, the bound without a visual system (docs/semantics.md, "
         "The question bound; summary.json also gives each row's own bound and its share of it).\n";
  if (!comparisons.empty())
    s += "† the best of its column, but its lead over the runner-up is not significant "
         "(paired Wilcoxon signed-rank test over folds, p >= 0.05; summary.json: comparisons).\n";
  return s;
}

std::string table_latex(const std::vector<SummaryEntry>& entries,
                        const std::vector<std::string>& policies,
                        const std::vector<std::string>& datasets, const std::vector<int>& recall_at,
                        const std::vector<Comparison>& comparisons) {
  const size_t per = recall_at.size() + 1;
  std::string s = "\\begin{tabular}{l" + std::string(per * datasets.size(), 'c') + "}\n\\toprule\n";
  for (const auto& d : datasets)
    s += " & \\multicolumn{" + std::to_string(per) + "}{c}{\\textit{" + latex_text(d) + "}}";
  s += " \\\\\nModel";
  for (size_t i = 0; i < datasets.size(); ++i) {
    for (int k : recall_at) s += " & " + Metric::recall_at(k).name();
    s += " & AUC";
  }
  s += " \\\\\n\\midrule\n";
  for (const auto& p : policies) {
    s += "\\textbf{" + latex_text(p) + "}";
    for (const auto& d : datasets) {
      for (int k : recall_at) {
        const std::string m = Metric::recall_at(k).name();
        const Statistic* st = find_statistic(entries, p, d, m);
        s += st ? " & " + format_fixed(100 * st->mean, 1) +
                      (lead_mark(entries, comparisons, policies, p, d, m).empty() ? ""
                                                                                  : "$^\\dagger$")
                : " & --";
      }
      const Statistic* st = find_statistic(entries, p, d, kAuc);
      s += st ? " & " + format_fixed(st->mean, 2) +
                    (lead_mark(entries, comparisons, policies, p, d, kAuc).empty() ? ""
                                                                                   : "$^\\dagger$")
              : " & --";
    }
    s += " \\\\\n";
  }
  if (has_bound(entries)) {
    s += "\\midrule\n";
    for (const bool blind : {false, true}) {
      s += blind ? "\\textit{Question bound (blind)}" : "\\textit{Question bound}";
      for (const auto& d : datasets) {
        for (int k : recall_at) {
          const Statistic* st =
              question_bound_cell(entries, policies, d, Metric::recall_at(k).name(), blind);
          s += st ? " & " + format_fixed(100 * st->mean, 1) : " & --";
        }
        const Statistic* st = question_bound_cell(entries, policies, d, kAuc, blind);
        s += st ? " & " + format_fixed(st->mean, 2) : " & --";
      }
      s += " \\\\\n";
    }
  }
  s += "\\bottomrule\n\\end{tabular}\n";
  if (!comparisons.empty())
    s += "% $^\\dagger$: best of its column, lead over the runner-up not significant "
         "(paired Wilcoxon signed-rank over folds, p >= 0.05)\n";
  return s;
}

}  // namespace curio
