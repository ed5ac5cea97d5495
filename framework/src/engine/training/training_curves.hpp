// SPDX-License-Identifier: MIT
// training/training_curves.hpp: training_curves.csv, a row per episode (episode, reward,
// recall, the policy's statistics, val_recall, val_auc), and its plots (private to the trainer).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <curio/engine/training/training_callback.hpp>

namespace curio {

/// Appends a row per played episode, with its validation cells empty; the header comes
/// with the first row, from that episode's statistics (named into `stat_names`).
void append_curve_rows(std::string& curves, std::vector<std::string>& stat_names,
                       const std::vector<TrainingEpisode>& played);

/// Puts a validation's `cells` (",recall,auc") into the row of its episode.
void fill_validation_cells(std::string& csv, int episode, const std::string& cells);

/// The columns of the CSV after episode, reward and recall, less the validation's.
std::vector<std::string> stat_columns(const std::string& csv);

/// training_curves.svg/.png (the recalls) and one chart per optimisation statistic, in `dir`.
void plot_curves(const std::filesystem::path& dir, const std::string& csv);

}  // namespace curio
