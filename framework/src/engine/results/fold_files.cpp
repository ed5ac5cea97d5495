// SPDX-License-Identifier: MIT
// The files of one fold (curio/engine/results/fold_files.hpp).
#include <curio/engine/results/fold_files.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/text_escape.hpp>
#include <curio/engine/rollout/question_bound.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>

#include "engine/results/csv_rows.hpp"

namespace curio {
namespace {

std::string quoted(const std::string& s) { return csv_text_cell(s); }

const char* kFoldHeader =
    "fold,image,dataset_index,num_objects,round,played,target,concept,reference,hops,answer_kind,"
    "recall,"
    "reward,known_bottom_up,known_top_down,correct_bottom_up,correct_top_down,question,answer";

const char* kBoundHeader =
    "fold,image,dataset_index,entries,right_at_start,reachable,blind_reachable";

}  // namespace

std::string fold_csv(const EpisodeLog& log, int fold, const AttributeSchema& schema) {
  std::string s = kFoldHeader;
  s += "\n";
  for (const auto& r : log.rounds) {
    s += std::to_string(fold) + "," + std::to_string(r.image) + "," +
         std::to_string(r.dataset_index) + "," + std::to_string(r.num_objects) + "," +
         std::to_string(r.round) + "," + (r.played ? "1" : "0") + ",";
    if (r.played) {
      s += std::to_string(r.choice.target) + "," + schema.concepts[r.choice.concept_index].name +
           "," + std::to_string(r.choice.reference) + "," + (r.choice.one_hop() ? "1" : "0") + "," +
           reply_kind_name(r.kind) + ",";
    } else {
      s += ",,,,,";
    }
    s += format_fixed(r.recall, 6) + "," + format_fixed(r.reward, 6) + "," +
         std::to_string(r.known_bottom_up) + "," + std::to_string(r.known_top_down) + "," +
         std::to_string(r.correct_bottom_up) + "," + std::to_string(r.correct_top_down) + "," +
         (r.played ? quoted(r.question) : "") + "," + (r.played ? quoted(r.answer) : "") + "\n";
  }
  return s;
}

std::string recognition_csv(const EpisodeLog& log, int fold) {
  std::string s = "fold,images_seen,accuracy\n";
  for (const auto& p : log.recognition)
    s += std::to_string(fold) + "," + std::to_string(p.images_seen) + "," +
         format_fixed(p.accuracy, 6) + "\n";
  return s;
}

FoldCurves read_fold_curves(const std::string& fold_csv_path,
                            const std::string& recognition_csv_path) {
  FoldCurves f;
  int last_image = -1;
  for_each_csv_row(fold_csv_path, kFoldHeader, 19, "fold", [&](const Cells& c) {
    const std::vector<std::string>& cells = c.cells;
    FoldRow row;
    row.image = c.integer(1, "image", 0);
    row.num_objects = c.integer(3, "num_objects", 0);
    row.round = c.integer(4, "round", 0);
    row.played = c.flag(5, "played");
    row.one_hop = cells[9] == "1";
    for (int k = 0; k < 3; ++k)
      if (cells[10] == reply_kind_name(static_cast<ReplyKind>(k))) row.kind = k;
    if (row.played && row.kind < 0)
      throw ConfigError(fold_csv_path, c.line, 1,
                        "column 'answer_kind': unknown kind '" + cells[10] + "'");
    const double recall = c.number(11, "recall", 0.0, 1.0);
    row.known_bottom_up = c.integer(13, "known_bottom_up", 0);
    row.known_top_down = c.integer(14, "known_top_down", 0);
    row.correct_bottom_up = c.integer(15, "correct_bottom_up", 0);
    row.correct_top_down = c.integer(16, "correct_top_down", 0);
    if (row.image != last_image) {
      f.recall.emplace_back();
      last_image = row.image;
    }
    f.recall.back().push_back(recall);
    f.rows.push_back(row);
  });
  if (!recognition_csv_path.empty()) {
    std::ifstream rin(recognition_csv_path);
    if (rin) {
      std::string line;
      std::getline(rin, line);
      int line_no = 1;
      while (std::getline(rin, line)) {
        ++line_no;
        if (line.empty()) continue;
        const auto cells = split_csv(line);
        if (cells.size() != 3)
          throw ConfigError(recognition_csv_path, line_no, 1, "expected 3 columns");
        const Cells c{recognition_csv_path, line_no, cells};
        f.recognition.push_back(
            {c.integer(1, "images_seen", 0), c.number(2, "accuracy", 0.0, 1.0)});
      }
    }
  }
  return f;
}

FoldCurves read_complete_fold(const std::string& unit_dir, int fold, const FoldShape& shape) {
  namespace fs = std::filesystem;
  const fs::path dir(unit_dir);
  const std::string csv = (dir / fold_file_name(fold)).string();
  const std::string recognition = (dir / recognition_file_name(fold)).string();
  const std::string recover = "; delete it and run curio-run --resume to recompute that fold";
  // The recognition file is written before the fold CSV, so a fold CSV without it was not
  // written by a finished unit.
  if (!fs::is_regular_file(recognition))
    throw ConfigError(recognition + ": missing beside " + fold_file_name(fold) +
                      " (the fold is incomplete); delete " + fold_file_name(fold) +
                      " and run curio-run --resume to recompute that fold");
  FoldCurves f = read_fold_curves(csv, recognition);
  const int per_image = shape.rounds + 1;
  const std::string expected =
      std::to_string(shape.images) + " images x rounds 0.." + std::to_string(shape.rounds) + " (" +
      std::to_string(static_cast<long long>(shape.images) * per_image) + " rows)";
  auto incomplete = [&](const std::string& what) {
    return ConfigError(csv + ": incomplete: " + what + ", but the protocol asks for " + expected +
                       recover);
  };
  if (static_cast<int>(f.recall.size()) != shape.images)
    throw incomplete("it holds " + std::to_string(f.recall.size()) + " images");
  for (size_t i = 0; i < f.rows.size(); ++i) {
    const FoldRow& r = f.rows[i];
    const int image = static_cast<int>(i) / per_image, round = static_cast<int>(i) % per_image;
    if (r.image != image || r.round != round)
      throw incomplete("row " + std::to_string(i + 2) + " is image " + std::to_string(r.image) +
                       " round " + std::to_string(r.round) + " where image " +
                       std::to_string(image) + " round " + std::to_string(round) + " belongs");
  }
  if (f.rows.size() != static_cast<size_t>(shape.images) * per_image)
    throw incomplete("it holds " + std::to_string(f.rows.size()) + " rows");
  if (!f.recognition.empty() && f.recognition.back().images_seen != shape.images)
    throw ConfigError(recognition + ": incomplete: its last row is after " +
                      std::to_string(f.recognition.back().images_seen) +
                      " images, not the fold's " + std::to_string(shape.images) + recover);
  return f;
}

std::string bound_csv(const EpisodeLog& log, int fold) {
  std::string s = std::string(kBoundHeader) + "\n";
  for (size_t i = 0; i < log.bounds.size(); ++i) {
    const ImageBound& b = log.bounds[i];
    s += std::to_string(fold) + "," + std::to_string(i) + "," +
         std::to_string(i < log.images.size() ? log.images[i].dataset_index : -1) + "," +
         std::to_string(b.entries) + "," + std::to_string(b.right_at_start) + "," +
         std::to_string(b.reachable) + "," + std::to_string(b.blind_reachable) + "\n";
  }
  return s;
}

std::vector<ImageBound> read_bound_csv(const std::string& path) {
  std::vector<ImageBound> out;
  for_each_csv_row(path, kBoundHeader, 7, "bound", [&](const Cells& c) {
    ImageBound b;
    b.entries = c.integer(3, "entries", 1);
    b.right_at_start = c.integer(4, "right_at_start", 0);
    b.reachable = c.integer(5, "reachable", 0);
    b.blind_reachable = c.integer(6, "blind_reachable", 0);
    if (b.right_at_start + b.reachable > b.entries || b.blind_reachable > b.entries)
      throw ConfigError(path, c.line, 1, "more entries right or reachable than the image has");
    out.push_back(b);
  });
  return out;
}

FoldCurves bound_curves(const std::vector<ImageBound>& bounds, int rounds, bool blind) {
  FoldCurves f;
  for (const ImageBound& b : bounds) {
    QuestionBound q;
    q.entries = b.entries;
    q.right_at_start = blind ? 0 : b.right_at_start;
    q.reachable = blind ? b.blind_reachable : b.reachable;
    std::vector<double> curve;
    // Rounded as a fold CSV rounds recall (6 decimals), so a policy that reaches the bound
    // has a share of exactly 1.
    for (int t = 0; t <= rounds; ++t) curve.push_back(std::round(q.recall_after(t) * 1e6) / 1e6);
    f.recall.push_back(std::move(curve));
  }
  return f;
}

std::vector<DialogRound> read_dialog(const std::string& fold_csv_path) {
  std::vector<DialogRound> out;
  for_each_csv_row(fold_csv_path, kFoldHeader, 19, "fold", [&](const Cells& c) {
    const std::vector<std::string>& cells = c.cells;
    DialogRound r;
    r.image = c.integer(1, "image", 0);
    r.dataset_index = c.integer(2, "dataset_index", 0);
    r.round = c.integer(4, "round", 0);
    if (!cells[6].empty()) r.target = c.integer(6, "target", 0);
    if (!cells[8].empty()) r.reference = c.integer(8, "reference", -1);
    r.concept = cells[7];
    r.kind = cells[10];
    r.recall = c.number(11, "recall", 0.0, 1.0);
    r.question = csv_text_value(cells[17]);
    r.answer = csv_text_value(cells[18]);
    out.push_back(std::move(r));
  });
  return out;
}

}  // namespace curio
