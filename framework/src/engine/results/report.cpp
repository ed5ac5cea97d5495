// SPDX-License-Identifier: MIT
// Report generation from results files (curio/engine/results/report.hpp).
#include <curio/engine/results/report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/run_errors.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/engine/results/fold_files.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/engine/results/plot.hpp>
#include <curio/engine/results/run_inputs.hpp>
#include <curio/engine/results/summary.hpp>
#include <curio/engine/results/tables.hpp>
#include <curio/engine/rollout/metrics.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>

#include "engine/results/report_html.hpp"

namespace curio {
namespace fs = std::filesystem;
namespace {

struct RunInfo {
  std::string experiment;
  std::vector<std::string> policies;  ///< labels
  std::vector<std::string> datasets;
  std::vector<int> recall_at;
  int folds = 0;
  int images_per_fold = 0;        ///< the protocol's (a dataset may have fewer: fit_to_data)
  std::vector<FoldShape> shapes;  ///< per dataset: images per fold, rounds
  std::vector<std::string> replicates{""};  ///< seed_<s> sub-directories of a several-seed run
};

RunInfo read_manifest(const fs::path& dir) {
  const fs::path path = dir / "manifest.json";
  if (!fs::exists(path))
    throw ConfigError(path.string() + ": not found; is '" + dir.string() +
                      "' a curio results directory?");
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(read_file(path.string()));
    RunInfo info;
    info.experiment = m.at("experiment").get<std::string>();
    for (const auto& p : m.at("plugins").at("policies")) info.policies.push_back(p.at("label"));
    // The protocol as the run read it: by its field table, its defaults Protocol{}'s.
    const Protocol protocol =
        read_protocol(config_yaml(m.at("config").value("protocol", nlohmann::json::object())),
                      path.string() + " (config.protocol)");
    for (const auto& d : m.at("datasets")) {
      info.datasets.push_back(d.at("name"));
      info.shapes.push_back({d.at("images_per_fold").get<int>(), protocol.rounds});
    }
    info.recall_at = protocol.recall_at;
    info.folds = protocol.folds;
    info.images_per_fold = protocol.images_per_fold;
    if (m.contains("seeds"))
      info.replicates = replicate_directories(m["seeds"].get<std::vector<uint64_t>>());
    return info;
  } catch (const std::exception& e) {
    throw ConfigError(path.string() + ": not a curio manifest: " + e.what());
  }
}

// Every fold of one (policy, dataset) that has a CSV (failed folds have none), each whole.
std::vector<FoldCurves> read_folds(const fs::path& results_dir, const std::string& policy,
                                   const RunInfo& info, const std::string& dataset) {
  const fs::path unit_dir = unit_directory(results_dir, policy, dataset);
  const size_t d = static_cast<size_t>(
      std::find(info.datasets.begin(), info.datasets.end(), dataset) - info.datasets.begin());
  std::vector<FoldCurves> out;
  for (const auto& replicate : info.replicates)
    for (int f = 0; f < info.folds; ++f) {
      const fs::path dir = unit_dir / replicate;
      const fs::path csv = dir / fold_file_name(f);
      if (!fs::exists(csv)) {
        const fs::path error = dir / fold_error_name(f);
        if (fs::exists(error)) continue;  // a failed fold, recorded as such
        throw ConfigError(csv.string() + ": missing (and no " + error.filename().string() +
                          " says the fold failed); the results directory is incomplete");
      }
      out.push_back(read_complete_fold(dir.string(), f, info.shapes.at(d)));
    }
  return out;
}

Series band(const std::string& label, const std::vector<std::vector<double>>& per_fold,
            const std::vector<double>& x) {
  Series s;
  s.label = label;
  s.x = x;
  for (size_t t = 0; t < x.size(); ++t) {
    std::vector<double> v;
    for (const auto& f : per_fold)
      if (t < f.size()) v.push_back(f[t]);
    const Statistic st = statistic(v);
    s.y.push_back(st.mean);
    s.lo.push_back(st.mean - st.ci95);
    s.hi.push_back(st.mean + st.ci95);
  }
  return s;
}

// A per-fold statistic keyed by x: within a fold, values at the same x are averaged; the
// band is over folds. `emit(fold, add)` calls add(x, value) for every observation.
template <class Emit>
Series keyed_band(const std::string& label, const std::vector<FoldCurves>& folds, Emit emit) {
  std::map<double, std::vector<double>> over_folds;
  for (const auto& f : folds) {
    std::map<double, std::pair<double, int>> acc;
    emit(f, [&](double x, double v) {
      acc[x].first += v;
      ++acc[x].second;
    });
    for (const auto& [x, sv] : acc) over_folds[x].push_back(sv.first / sv.second);
  }
  Series s;
  s.label = label;
  for (const auto& [x, values] : over_folds) {
    const Statistic st = statistic(values);
    s.x.push_back(x);
    s.y.push_back(st.mean);
    s.lo.push_back(st.mean - st.ci95);
    s.hi.push_back(st.mean + st.ci95);
  }
  return s;
}

// The rows of each image's last round, where the per-image quantities are final.
template <class F>
void for_each_final_row(const FoldCurves& f, F fn) {
  for (size_t i = 0; i < f.rows.size(); ++i)
    if (i + 1 == f.rows.size() || f.rows[i + 1].image != f.rows[i].image) fn(f.rows[i]);
}

int dialog_length(const FoldCurves& f, int image) {
  int n = 0;
  for (const auto& r : f.rows) n += r.image == image && r.played;
  return n;
}

void write_chart(const fs::path& dir, const std::string& stem, const Chart& chart, bool plots,
                 std::vector<std::string>& written) {
  if (!plots) return;
  write_file_atomic((dir / (stem + ".svg")).string(), chart_svg(chart));
  write_file_atomic((dir / (stem + ".png")).string(), chart_png(chart));
  written.push_back((dir / (stem + ".svg")).string());
  written.push_back((dir / (stem + ".png")).string());
}

// A centred moving average: a per-image series is noise at the scale of one image.
Series smoothed(Series s, int window) {
  auto avg = [window](const std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      const size_t a = i >= static_cast<size_t>(window / 2) ? i - window / 2 : 0;
      const size_t b = std::min(v.size(), i + window / 2 + 1);
      double sum = 0;
      for (size_t j = a; j < b; ++j) sum += v[j];
      out[i] = sum / static_cast<double>(b - a);
    }
    return out;
  };
  s.y = avg(s.y);
  if (s.lo.size() == s.y.size()) s.lo = avg(s.lo);
  if (s.hi.size() == s.y.size()) s.hi = avg(s.hi);
  return s;
}

// What the dialog viewer embeds: the first kViewerFolds folds and kViewerImages images of
// every (policy, split), their played rounds, and each shown image's file and boxes.
constexpr int kViewerFolds = 2;
constexpr int kViewerImages = 8;

// "" when the reference's protocol is the run's (or it names none), else the difference:
// "folds 12, rounds 50 (this run: folds 2, rounds 20)".
std::string protocol_difference(const report_html::Reference& reference, const RunInfo& info) {
  std::map<std::string, int> run{
      {"folds", info.folds},
      {"images_per_fold", info.images_per_fold},
      {"rounds", info.shapes.empty() ? Protocol{}.rounds : info.shapes[0].rounds}};
  for (const FoldShape& s : info.shapes)
    run["images_per_fold"] = std::min(run["images_per_fold"], s.images);
  std::string theirs, ours;
  for (const auto& [key, value] : reference.protocol) {
    const auto it = run.find(key);
    if (it == run.end() || it->second == value) continue;
    theirs += (theirs.empty() ? "" : ", ") + key + " " + std::to_string(value);
    ours += (ours.empty() ? "" : ", ") + key + " " + std::to_string(it->second);
  }
  return theirs.empty() ? "" : theirs + " (this run: " + ours + ")";
}

// A copy of one shown image inside the results folder (viewer_images/<split>/<stem>.jpg, at
// most 480 px wide), so that report.html keeps its images when the folder is copied or
// opened elsewhere; the data cache it came from stays on this machine. Returns the path
// relative to the folder, or "" when the image cannot be read.
std::string viewer_image(const fs::path& dir, const std::string& split, const std::string& source) {
  const fs::path rel =
      fs::path("viewer_images") / split / (fs::path(source).stem().string() + ".jpg");
  cv::Mat image;
  try {
    if (fs::is_regular_file(source)) image = cv::imread(source, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) return "";
  if (image.cols > 480) {
    // The boxes are drawn in the scene's pixel coordinates, scaled by the page: any width works.
    cv::Mat small;
    cv::resize(image, small,
               cv::Size(480, static_cast<int>(std::lround(image.rows * 480.0 / image.cols))), 0, 0,
               cv::INTER_AREA);
    image = small;
  }
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
  write_file_atomic((dir / rel).string(), std::string(jpeg.begin(), jpeg.end()));
  return rel.string();
}

// What the page says about the viewer's reach, so that nobody looks for fold 5 in it.
std::string viewer_limit(const RunInfo& info) {
  const int folds = std::min(kViewerFolds, info.folds);
  return "The viewer holds the first " + std::to_string(folds) + " of the " +
         std::to_string(info.folds) + " folds and the first " + std::to_string(kViewerImages) +
         " images of each (of " + std::to_string(info.images_per_fold) +
         "), to keep this page small. Every dialog of every fold is in the fold CSVs "
         "(<policy>/<split>/fold_NN.csv, docs/results-format.md).";
}

nlohmann::json dialog_data(const fs::path& dir, const RunInfo& info,
                           const nlohmann::json& manifest) {
  nlohmann::json d;
  d["splits"] = info.datasets;
  d["folds"] = nlohmann::json::array();
  for (int f = 0; f < std::min(kViewerFolds, info.folds); ++f) d["folds"].push_back(f);
  d["images_shown"] = nlohmann::json::array();
  for (int i = 0; i < kViewerImages; ++i) d["images_shown"].push_back(i);
  d["policies"] = nlohmann::json::array();
  std::map<std::string, std::set<int>> used;  // split -> dataset indices shown
  for (const auto& p : info.policies) {
    nlohmann::json runs = nlohmann::json::object();
    for (const auto& split : info.datasets)
      for (int f = 0; f < std::min(kViewerFolds, info.folds); ++f) {
        const fs::path csv =
            unit_directory(dir, p, split, info.replicates.front()) / fold_file_name(f);
        if (!fs::exists(csv)) continue;
        nlohmann::json images = nlohmann::json::object();
        for (const DialogRound& r : read_dialog(csv.string())) {
          if (r.image >= kViewerImages) continue;
          if (r.round > 0 && r.question.empty()) continue;  // after the dialog ended
          nlohmann::json& im = images[std::to_string(r.image)];
          im["dataset_index"] = r.dataset_index;
          used[split].insert(r.dataset_index);
          im["rounds"].push_back({{"target", r.target},
                                  {"reference", r.reference},
                                  {"concept", r.concept},
                                  {"kind", r.kind},
                                  {"question", r.question},
                                  {"answer", r.answer},
                                  {"recall", r.recall}});
        }
        runs[split][std::to_string(f)] = images;
      }
    d["policies"].push_back({{"label", p}, {"runs", runs}});
  }
  d["scenes"] = nlohmann::json::object();
  for (const auto& ds : manifest.value("datasets", nlohmann::json::array())) {
    const std::string name = ds.value("name", "");
    if (!used.count(name)) continue;
    nlohmann::json scenes = nlohmann::json::object();
    try {
      const Dataset data =
          load_dataset(ds.value("directory", ""), ds.value("schema", ""), name, false);
      for (int i : used[name]) {
        if (i < 0 || i >= data.size()) continue;
        const ImageRef& ref = data.view.images[static_cast<size_t>(i)];
        nlohmann::json boxes = nlohmann::json::array();
        for (const Box& b : ref.boxes) boxes.push_back({b.x1, b.y1, b.x2, b.y2});
        scenes[std::to_string(i)] = {{"image", viewer_image(dir, name, ref.image_path)},
                                     {"width", ref.width},
                                     {"height", ref.height},
                                     {"boxes", boxes},
                                     {"objects", static_cast<int>(ref.boxes.size())}};
      }
    } catch (const std::exception&) {
      // The dataset moved or was removed: the viewer shows the dialogs without the image.
    }
    d["scenes"][name] = scenes;
  }
  return d;
}

// summary.json of a results directory from its fold files (damaged ones are refused).
DirectorySummary resummarize(const fs::path& dir, const RunInfo& info, const std::string& who) {
  const DirectorySummary summary =
      summarize_directory(dir.string(), info.policies, info.datasets, info.shapes, info.folds,
                          info.recall_at, info.replicates);
  if (summary.failed == summary.units && summary.units > 0)
    throw RunFailed(who + ": every fold (" + std::to_string(summary.units) +
                    ") failed; the first: " + summary.first_failure);
  write_file_atomic((dir / "summary.json").string(),
                    summary_json(info.experiment, summary.entries, summary.comparisons));
  return summary;
}

// table.md and table.tex: Table 1 of the paper, from summary.json.
void write_tables(const fs::path& dir, const RunInfo& info,
                  const std::vector<SummaryEntry>& entries, std::vector<std::string>& written) {
  const std::vector<Comparison> comparisons =
      read_summary_comparisons((dir / "summary.json").string());
  write_file_atomic(
      (dir / "table.md").string(),
      table_markdown(entries, info.policies, info.datasets, info.recall_at, comparisons));
  write_file_atomic((dir / "table.tex").string(), table_latex(entries, info.policies, info.datasets,
                                                              info.recall_at, comparisons));
  written.push_back((dir / "table.md").string());
  written.push_back((dir / "table.tex").string());
}

// How each policy learns on one split: graph recall by dialog round and the visual system's
// held-out accuracy by images seen, each a band over folds.
struct ProgressCharts {
  Chart recall, recog;
};

ProgressCharts progress_charts(const fs::path& dir, const RunInfo& info, const std::string& d) {
  ProgressCharts c{{"Graph recall on " + d,
                    "dialog round",
                    "graph recall",
                    {},
                    0.0,
                    1.0,
                    "mean ± 95% CI over folds"},
                   {"Visual recognition on " + d + " (held-out folds)",
                    "images seen in the fold",
                    "accuracy",
                    {},
                    0.0,
                    1.0,
                    "mean ± 95% CI over folds"}};
  for (const auto& p : info.policies) {
    const auto folds = read_folds(dir, p, info, d);
    if (folds.empty()) continue;
    std::vector<std::vector<double>> curves, vr;
    for (const auto& f : folds) {
      curves.push_back(mean_curve(f));
      std::vector<double> acc;
      for (const auto& r : f.recognition) acc.push_back(r.accuracy);
      if (!acc.empty()) vr.push_back(acc);
    }
    std::vector<double> rounds(curves[0].size());
    for (size_t t = 0; t < rounds.size(); ++t) rounds[t] = static_cast<double>(t);
    c.recall.series.push_back(
        band(p + " (n=" + std::to_string(folds.size()) + ")", curves, rounds));
    if (!vr.empty() && !folds[0].recognition.empty()) {
      std::vector<double> seen;
      for (const auto& r : folds[0].recognition) seen.push_back(r.images_seen);
      c.recog.series.push_back(band(p, vr, seen));
    }
  }
  return c;
}

// Figure 4 of the paper: question types, object counts, reply kinds, and the share of
// the memory that vision and answers fill over the episode.
struct DialogCharts {
  Chart one_hop, by_k, length_k, valid_k, bottom_up, length_t;
};

DialogCharts empty_dialog_charts(const std::string& d) {
  return {{"One-hop questions by round on " + d,
           "dialog round",
           "share of questions",
           {},
           0.0,
           1.0,
           "mean ± 95% CI over folds"},
          {"Final recall by number of objects on " + d,
           "objects in the image",
           "graph recall after the dialog",
           {},
           0.0,
           1.0,
           "mean ± 95% CI over folds"},
          {"Dialog length by number of objects on " + d,
           "objects in the image",
           "rounds played",
           {},
           0.0,
           50.0,
           "mean ± 95% CI over folds"},
          {"Valid answers by number of objects on " + d,
           "objects in the image",
           "share of replies that answer",
           {},
           0.0,
           1.0,
           "mean ± 95% CI over folds"},
          {"Memory filled bottom-up over the episode on " + d,
           "image in the fold",
           "share of entries right from vision",
           {},
           0.0,
           1.0,
           "at the end of each dialog; the rest of the recall comes from answers"},
          {"Dialog length over the episode on " + d,
           "image in the fold",
           "rounds played",
           {},
           0.0,
           50.0,
           "mean ± 95% CI over folds"}};
}

// One policy's series on each of the dialog charts.
void add_dialog_series(DialogCharts& c, const std::string& p,
                       const std::vector<FoldCurves>& folds) {
  c.one_hop.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for (const auto& r : f.rows)
      if (r.played) add(r.round, r.one_hop ? 1.0 : 0.0);
  }));
  c.by_k.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for (size_t i = 0; i < f.recall.size(); ++i) {
      int k = 0;
      for (const auto& r : f.rows)
        if (r.image == static_cast<int>(i)) k = r.num_objects;
      add(k, f.recall[i].back());
    }
  }));
  c.length_k.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for_each_final_row(f, [&](const FoldRow& r) { add(r.num_objects, dialog_length(f, r.image)); });
  }));
  c.valid_k.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for (const auto& r : f.rows)
      if (r.played) add(r.num_objects, r.kind == 0 ? 1.0 : 0.0);
  }));
  c.bottom_up.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for_each_final_row(f, [&](const FoldRow& r) {
      // recall = correct entries / all entries, so the bottom-up share of all entries
      // is recall scaled by the bottom-up share of the correct ones.
      const int correct = r.correct_bottom_up + r.correct_top_down;
      add(r.image, correct > 0 ? f.recall[r.image].back() * r.correct_bottom_up / correct : 0.0);
    });
  }));
  c.length_t.series.push_back(keyed_band(p, folds, [](const FoldCurves& f, auto add) {
    for_each_final_row(f, [&](const FoldRow& r) { add(r.image, dialog_length(f, r.image)); });
  }));
}

DialogCharts dialog_charts(const fs::path& dir, const RunInfo& info, const std::string& d) {
  DialogCharts c = empty_dialog_charts(d);
  for (const auto& p : info.policies) {
    const auto folds = read_folds(dir, p, info, d);
    if (folds.empty()) continue;
    c.length_k.y_max = c.length_t.y_max = static_cast<double>(folds[0].rounds());
    add_dialog_series(c, p, folds);
  }
  // The two per-image series through the fold are smoothed (one image is noise).
  for (auto& se : c.bottom_up.series) se = smoothed(se, 5);
  for (auto& se : c.length_t.series) se = smoothed(se, 5);
  c.bottom_up.footnote = c.length_t.footnote = "mean over folds, moving average over 5 images";
  return c;
}

void write_split_charts(const fs::path& dir, const std::string& d, const ProgressCharts& progress,
                        const DialogCharts& dialog, bool plots, std::vector<std::string>& written) {
  write_chart(dir, "recall_vs_round_" + d, progress.recall, plots, written);
  write_chart(dir, "one_hop_by_round_" + d, dialog.one_hop, plots, written);
  write_chart(dir, "recall_by_objects_" + d, dialog.by_k, plots, written);
  write_chart(dir, "dialog_length_by_objects_" + d, dialog.length_k, plots, written);
  write_chart(dir, "valid_by_objects_" + d, dialog.valid_k, plots, written);
  write_chart(dir, "bottom_up_over_episode_" + d, dialog.bottom_up, plots, written);
  write_chart(dir, "dialog_length_over_episode_" + d, dialog.length_t, plots, written);
  write_chart(dir, "recognition_" + d, progress.recog, plots && !progress.recog.series.empty(),
              written);
}

// report.html's section of one split: its charts, each with a caption saying what to read
// in it.
std::string split_figures_html(const std::string& d, bool has_recognition) {
  using report_html::figure;
  std::string figures = "<h2>" + report_html::escape(d) + "</h2>\n";
  figures += figure("recall_vs_round_" + d + ".svg",
                    "Graph recall after each dialog round (mean over the fold's images), "
                    "with its 95% band over folds: how fast each policy's questions fill "
                    "the belief graph correctly.");
  if (has_recognition)
    figures += figure("recognition_" + d + ".svg",
                      "Accuracy of the visual system on the held-out folds as it learns "
                      "from the answers, by images seen: better questions teach better eyes.");
  figures += figure("one_hop_by_round_" + d + ".svg",
                    "Share of one-hop questions (grounded on a reference object) in each round.");
  figures += figure("recall_by_objects_" + d + ".svg",
                    "Final graph recall by the number of objects in the image.");
  figures += figure("dialog_length_by_objects_" + d + ".svg",
                    "Rounds played before the dialog ended, by the number of objects.");
  figures += figure("valid_by_objects_" + d + ".svg",
                    "Share of questions the Oracle could answer (neither ambiguous nor "
                    "invalid), by the number of objects.");
  figures += figure("bottom_up_over_episode_" + d + ".svg",
                    "Share of the graph the visual system fills correctly before any "
                    "question, image by image through the fold (moving average of 5).");
  figures += figure("dialog_length_over_episode_" + d + ".svg",
                    "Rounds played per image through the fold (moving average of 5): the "
                    "dialogs get shorter as the visual system learns.");
  return figures;
}

// The reference numbers the manifest names (outputs.reference), when they exist and were
// measured with this run's protocol; otherwise a note saying why none are shown.
struct ReferenceRows {
  std::optional<report_html::Reference> reference;
  std::string note;  ///< HTML, "" when there is nothing to say
};

ReferenceRows reference_rows(const nlohmann::json& manifest, const RunInfo& info) {
  ReferenceRows out;
  if (!manifest.contains("reference") || !manifest["reference"].is_string()) return out;
  const std::string path = manifest["reference"].get<std::string>();
  if (fs::exists(path))
    out.reference = report_html::read_reference(path);
  else
    out.note = "<p class=\"note\">The reference numbers (" + report_html::escape(path) +
               ") were not found.</p>\n";
  // Numbers of another protocol are not comparable: no rows then, and a line saying why.
  if (out.reference) {
    const std::string differs = protocol_difference(*out.reference, info);
    if (!differs.empty()) {
      out.note = "<p class=\"note\">" + report_html::escape(out.reference->source) +
                 " is not shown beside this run: it was measured with " +
                 report_html::escape(differs) + ".</p>\n";
      out.reference.reset();
    }
  }
  return out;
}

// report.html: the results table, the figures of every split and the dialog viewer.
void write_report_html(const fs::path& dir, const RunInfo& info,
                       const std::vector<SummaryEntry>& entries, const std::string& figures,
                       std::vector<std::string>& written) {
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file((dir / "manifest.json").string()));
  const ReferenceRows ref = reference_rows(manifest, info);
  const std::vector<Comparison> comparisons =
      read_summary_comparisons((dir / "summary.json").string());
  const std::string body =
      report_html::results_table(entries, comparisons, info.policies, info.datasets, info.recall_at,
                                 ref.reference ? &*ref.reference : nullptr) +
      ref.note + figures +
      report_html::dialog_viewer(dialog_data(dir, info, manifest), viewer_limit(info)) +
      "<p class=\"note\">Files: manifest.json (what ran), run.json, summary.json, table.md, "
      "table.tex, per-fold CSVs (docs/results-format.md).</p>\n";
  const std::string html = report_html::page(info.experiment, body);
  write_file_atomic((dir / "report.html").string(), html);
  written.push_back((dir / "report.html").string());
}

// One shard directory of a run split by curio-run --shard I/N.
struct Shard {
  fs::path dir;
  nlohmann::ordered_json run, manifest;
  int index = 0, count = 0;
};

// Each directory's run.json and manifest.json, refused when it is no shard.
std::vector<Shard> read_shards(const std::vector<std::string>& shard_dirs) {
  std::vector<Shard> shards;
  for (const auto& d : shard_dirs) {
    Shard s;
    s.dir = d;
    try {
      s.run = nlohmann::ordered_json::parse(read_file((s.dir / "run.json").string()));
      s.manifest = nlohmann::ordered_json::parse(read_file((s.dir / "manifest.json").string()));
      const std::string shard = s.run.value("shard", "");
      if (std::sscanf(shard.c_str(), "%d/%d", &s.index, &s.count) != 2)
        throw Error(
            "run.json has no \"shard\": it is not a shard of a run (curio-run --shard I/N)");
    } catch (const std::exception& e) {
      throw Error("--merge: '" + d + "': " + e.what());
    }
    shards.push_back(std::move(s));
  }
  return shards;
}

// The shards must be the N pieces of one run: one configuration, one set of inputs, each
// index once and none missing. Another build only warns: its numbers may still agree.
void check_shards_join(const std::vector<Shard>& shards) {
  const Shard& first = shards.front();
  std::vector<int> seen(static_cast<size_t>(first.count), 0);
  for (const Shard& s : shards) {
    if (s.run.value("computation_hash", "") != first.run.value("computation_hash", ""))
      throw Error("--merge: '" + s.dir.string() + "' ran another configuration than '" +
                  first.dir.string() + "' (computation hash " +
                  s.run.value("computation_hash", "") + " vs " +
                  first.run.value("computation_hash", "") + "); refusing to mix them");
    if (s.count != first.count || s.index < 0 || s.index >= s.count)
      throw Error("--merge: '" + s.dir.string() + "' is shard " + s.run.value("shard", "") +
                  ", not one of " + std::to_string(first.count));
    if (seen[static_cast<size_t>(s.index)]++)
      throw Error("--merge: shard " + s.run.value("shard", "") + " is named twice");
    if (const std::string changed = input_difference(first.run.value("inputs", nlohmann::json()),
                                                     s.run.value("inputs", nlohmann::json()));
        !changed.empty())
      throw Error("--merge: '" + s.dir.string() + "' read other inputs than '" +
                  first.dir.string() + "' (" + changed + "); refusing to mix them");
    if (s.run.value("code", "") != first.run.value("code", ""))
      spdlog::warn("--merge: '{}' was computed by another build than '{}'", s.dir.string(),
                   first.dir.string());
  }
  for (size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      throw Error("--merge: shard " + std::to_string(i) + "/" + std::to_string(first.count) +
                  " is missing");
}

// The shards' unit files, each from the one shard that ran it.
void copy_fold_files(const std::vector<Shard>& shards, const fs::path& out) {
  for (const Shard& s : shards)
    for (const auto& entry : fs::recursive_directory_iterator(s.dir)) {
      if (!entry.is_regular_file()) continue;
      const fs::path rel = fs::relative(entry.path(), s.dir);
      const auto depth = std::distance(rel.begin(), rel.end());  // policy/split[/seed_s]/file
      if (depth != 3 && depth != 4) continue;
      const std::string name = rel.filename().string();
      if (name.rfind("fold_", 0) != 0 || name.find(".tmp.") != std::string::npos) continue;
      const fs::path target = out / rel;
      if (fs::exists(target)) throw Error("--merge: '" + rel.string() + "' is in two shards");
      write_file_atomic(target.string(), read_file(entry.path().string()));
    }
}

// The first shard's manifest, no longer a shard's: the merged run's failed folds and where
// each piece ran.
void write_merged_manifest(const fs::path& out, const std::vector<Shard>& shards,
                           const DirectorySummary& summary) {
  nlohmann::ordered_json m = shards.front().manifest;
  m.erase("shard");
  m["failed_folds"] = summary.failed;
  m["merged_from"] = nlohmann::ordered_json::array();
  for (const Shard& s : shards)
    m["merged_from"].push_back({{"directory", fs::absolute(s.dir).lexically_normal().string()},
                                {"shard", s.run.value("shard", "")},
                                {"host", s.manifest.value("host", "")},
                                {"wall_seconds", s.manifest.value("wall_seconds", 0.0)}});
  write_file_atomic((out / "manifest.json").string(), m.dump(2) + "\n");
}

}  // namespace

std::vector<std::string> write_report(const std::string& results_dir,
                                      const ReportOptions& options) {
  const fs::path dir(results_dir);
  // Only into a directory curio made: a report must not scatter files through a folder
  // that merely holds a manifest.json.
  if (inspect_output_directory(results_dir, "results") != OutputState::owned)
    throw Error("'" + results_dir + "' is not a results directory of curio-run (it has no " +
                kOwnerMarker +
                " naming it as results); curio-report writes only into "
                "directories that curio owns");
  const RunInfo info = read_manifest(dir);
  if (options.recompute) resummarize(dir, info, "curio-report --recompute");
  const std::vector<SummaryEntry> entries = read_summary_json((dir / "summary.json").string());
  std::vector<std::string> written;
  if (options.tables) write_tables(dir, info, entries, written);
  std::string figures;
  for (const auto& d : info.datasets) {
    const ProgressCharts progress = progress_charts(dir, info, d);
    const DialogCharts dialog = dialog_charts(dir, info, d);
    write_split_charts(dir, d, progress, dialog, options.plots, written);
    if (options.plots) figures += split_figures_html(d, !progress.recog.series.empty());
  }
  write_report_html(dir, info, entries, figures, written);
  return written;
}

std::vector<std::string> merge_shards(const std::string& out_dir,
                                      const std::vector<std::string>& shard_dirs,
                                      const ReportOptions& options) {
  if (shard_dirs.empty()) throw Error("--merge: name the shard directories to join");
  const std::vector<Shard> shards = read_shards(shard_dirs);
  check_shards_join(shards);
  const Shard& first = shards.front();

  check_output_directory(out_dir, "results", false, "--merge output");
  const DirectoryLock lock(out_dir, "curio-report --merge");
  const fs::path out(out_dir);
  copy_fold_files(shards, out);
  nlohmann::ordered_json run = first.run;
  run.erase("shard");
  mark_output_directory(out.string(), "results");
  write_file_atomic((out / "run.json").string(), run.dump(2) + "\n");

  const DirectorySummary summary = resummarize(out, read_manifest(first.dir), "--merge");
  write_merged_manifest(out, shards, summary);
  ReportOptions drawn = options;
  drawn.recompute = false;  // summary.json was just written from the merged folds
  return write_report(out.string(), drawn);
}

}  // namespace curio
