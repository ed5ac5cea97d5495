// SPDX-License-Identifier: MIT
// engine/results/report_html.hpp: the pieces of report.html (tables, figures, the dialog viewer).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/results/summary.hpp>

namespace curio::report_html {

/// Numbers to print beside curio's (outputs.reference), e.g. the paper's Table 1:
/// values[label][split][metric], R@K in percent and AUC as a fraction, as papers print them.
struct Reference {
  std::string source;
  std::string label = "reference";  ///< the row header of its numbers, e.g. "paper"
  std::map<std::string, std::map<std::string, std::map<std::string, double>>> values;
  /// The protocol its numbers were measured with (folds, images_per_fold, rounds), when the
  /// file says; the report prints the rows only beside a run with the same protocol.
  std::map<std::string, int> protocol;
};
/// Reads a reference YAML file: {source: TEXT, label: ROW HEADER, rows: {LABEL: {SPLIT:
/// {METRIC: VALUE}}}}.
Reference read_reference(const std::string& path);

/// Table 1 as HTML: a row per policy, per split R@K... and AUC with ± CI; the best mean of
/// every column in bold, with † where its lead is not significant (lead_mark); the
/// reference's row under each policy that has one.
std::string results_table(const std::vector<SummaryEntry>& entries,
                          const std::vector<Comparison>& comparisons,
                          const std::vector<std::string>& policies,
                          const std::vector<std::string>& datasets,
                          const std::vector<int>& recall_at, const Reference* reference);

/// <figure> with the SVG and a caption saying what it shows.
std::string figure(const std::string& svg_file, const std::string& caption);

/// The dialog viewer: a policy (and optionally a second one beside it), a split, a fold
/// and an image; the image with numbered boxes, then per round the question, the reply,
/// the entry it set and the recall, with the round's target and reference highlighted.
/// `dialogs` is the JSON the page embeds (see report.cpp).
/// `limit_note` says which folds and images it holds.
std::string dialog_viewer(const nlohmann::json& dialogs, const std::string& limit_note);

/// The page around everything.
std::string page(const std::string& title, const std::string& body);

std::string escape(const std::string& s);

}  // namespace curio::report_html
