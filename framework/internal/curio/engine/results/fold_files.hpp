// SPDX-License-Identifier: MIT
// curio/engine/results/fold_files.hpp: the files of one fold (docs/results-format.md): its
// rounds, its recognition curve and its question bound, written and read back strictly.
#pragma once

#include <string>
#include <vector>

#include <curio/engine/rollout/metrics.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/schema.hpp>

namespace curio {

/// The CSV of one fold: a header line, then one row per image and round 0..T.
std::string fold_csv(const EpisodeLog& log, int fold, const AttributeSchema& schema);
/// The recognition curve of one fold: images_seen,accuracy.
std::string recognition_csv(const EpisodeLog& log, int fold);
/// Reads a fold back (for curio-report); located errors on malformed files.
FoldCurves read_fold_curves(const std::string& fold_csv_path,
                            const std::string& recognition_csv_path);

/// What a finished fold holds: `images` images, each with the rows of rounds 0..`rounds`.
struct FoldShape {
  int images = 0;
  int rounds = 0;
};
/// A finished unit's files, read and checked complete: the fold CSV holds every row of
/// `shape` in order, the recognition CSV is there and ends at the fold's last image, and a
/// bound file, when there is one, holds every image. A short, cut or missing file is a
/// located ConfigError that says how to recover: damaged results are refused, never
/// summarised.
FoldCurves read_complete_fold(const std::string& unit_dir, int fold, const FoldShape& shape);

/// One played round of a fold CSV, as the report's dialog viewer shows it.
struct DialogRound {
  int image = 0, dataset_index = 0, round = 0;
  int target = -1, reference = -1;
  std::string concept, kind, question, answer;
  double recall = 0.0;
};
/// Every row of a fold CSV (round 0 included: its recall is the one after f_v).
std::vector<DialogRound> read_dialog(const std::string& fold_csv_path);

/// That file's text: fold,image,dataset_index,entries,right_at_start,reachable,blind_reachable.
std::string bound_csv(const EpisodeLog& log, int fold);
/// Reads it back; a malformed file is a ConfigError naming the line.
std::vector<ImageBound> read_bound_csv(const std::string& path);
/// The bound as a recall curve over rounds 0..T per image (blind: from uniform memories),
/// so that it is summarised like a policy's fold.
FoldCurves bound_curves(const std::vector<ImageBound>& bounds, int rounds, bool blind);

}  // namespace curio
