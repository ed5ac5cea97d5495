// SPDX-License-Identifier: MIT
// End to end: report.html of a tiny run: an HTML table with the best values in bold and
// the reference numbers beside them, captioned figures, and the dialog viewer's data.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;
using curio::testing::shell_quote;

TEST(CurioReportHtml, TablesFiguresReferenceAndDialogs) {
  const fs::path root =
      fs::temp_directory_path() / ("curio_report_html_" + std::to_string(::getpid()));
  fs::create_directories(root);
  ::setenv("CURIO_CACHE_DIR", (root / "cache").c_str(), 1);
  std::ofstream(root / "ref.yaml") << "source: made-up numbers\nlabel: made-up\nrows:\n"
                                      "  Random:\n    tiny: {R@1: 12.5, AUC: 0.5}\n";
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
          shell_quote(std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml") +
          " --quiet --set datasets.tiny.path=" + shell_quote((root / "data").string()) +
          " --set output_dir=" + shell_quote((root / "out").string()) +
          " --set outputs.reference=" + shell_quote((root / "ref.yaml").string()),
      root / "io");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const std::string html = read_text(root / "out/tiny/report.html");
  EXPECT_EQ(html.find("<pre>"), std::string::npos) << "the table is HTML, not Markdown";
  EXPECT_NE(html.find("<table class=\"results\">"), std::string::npos);
  EXPECT_NE(html.find("<b>"), std::string::npos) << "the best value of a column is bold";
  EXPECT_NE(html.find("<tr class=\"reference\"><td>&nbsp;&nbsp;made-up</td><td>12.5</td>"),
            std::string::npos);
  EXPECT_NE(html.find("Grey rows: made-up numbers."), std::string::npos);
  size_t captions = 0;
  for (size_t at = 0; (at = html.find("<figcaption>", at)) != std::string::npos; ++at) ++captions;
  EXPECT_EQ(captions, 8u);
  // The viewer's data: both policies, fold 0, image 0 with its rounds and its scene's boxes.
  const size_t a = html.find("id=\"dialog-data\">") + 17;
  const auto data = nlohmann::json::parse(html.substr(a, html.find("</script>", a) - a));
  ASSERT_EQ(data["policies"].size(), 2u);
  const auto& image0 = data["policies"][0]["runs"]["tiny"]["0"]["0"];
  ASSERT_FALSE(image0["rounds"].empty());
  EXPECT_EQ(image0["rounds"][0]["question"], "");  // round 0: f_v only
  EXPECT_FALSE(image0["rounds"][1]["question"].get<std::string>().empty());
  const auto& scene = data["scenes"]["tiny"][std::to_string(image0["dataset_index"].get<int>())];
  EXPECT_EQ(scene["width"], 120);
  EXPECT_FALSE(scene["boxes"].empty());
  EXPECT_TRUE(fs::exists(root / "out/tiny" / scene["image"].get<std::string>()))
      << "the image path is relative to the report";
  // Legends fit: the right margin grows with the longest label.
  const std::string svg = read_text(root / "out/tiny/recall_vs_round_tiny.svg");
  EXPECT_NE(svg.find("Entropy+Context (n=2)"), std::string::npos);
  // The page says how far the viewer reaches.
  EXPECT_NE(
      html.find(
          "The viewer holds the first 2 of the 2 folds and the first 8 images of each (of 3)"),
      std::string::npos);

  // Shareable: the shown images are copies inside the folder, so a moved folder keeps them
  // even when the dataset and the cache are gone.
  const std::string image = scene["image"].get<std::string>();
  EXPECT_EQ(image.rfind("viewer_images/tiny/", 0), 0u) << image;
  fs::rename(root / "out", root / "moved");
  fs::remove_all(root / "data");
  fs::remove_all(root / "cache");
  EXPECT_TRUE(fs::is_regular_file(root / "moved/tiny" / image));
  EXPECT_GT(fs::file_size(root / "moved/tiny" / image), 100u);
  fs::remove_all(root);
}

// A long label widens the chart instead of squeezing its plot, the rounds axis has whole
// ticks, the HTML table carries the † marks, and a reference of another protocol is not
// printed beside the run (a line names the difference).
TEST(CurioReportHtml, WideLegendsWholeRoundsDaggersAndProtocols) {
  const fs::path root =
      fs::temp_directory_path() / ("curio_report_wide_" + std::to_string(::getpid()));
  fs::create_directories(root);
  ::setenv("CURIO_CACHE_DIR", (root / "cache").c_str(), 1);
  std::ofstream(root / "ref.yaml") << "source: made-up numbers\nlabel: made-up\n"
                                      "protocol: {folds: 12, images_per_fold: 50, rounds: 50}\n"
                                      "rows:\n  Random:\n    tiny: {R@1: 12.5, AUC: 0.5}\n";
  const std::string label = "A policy with a rather long label indeed";
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
          shell_quote(std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml") +
          " --quiet --set datasets.tiny.path=" + shell_quote((root / "data").string()) +
          " --set output_dir=" + shell_quote((root / "out").string()) +
          " --set outputs.reference=" + shell_quote((root / "ref.yaml").string()) +
          " --set protocol.rounds=20 --set 'protocol.recall_at=[1, 5]'" + " --set " +
          shell_quote("policies.1.label=" + label),
      root / "io");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const std::string svg = read_text(root / "out/tiny/recall_vs_round_tiny.svg");
  const size_t w = svg.find("width=\"") + 7;
  EXPECT_GT(std::stod(svg.substr(w, svg.find('"', w) - w)), 640.0) << "the canvas grows";
  for (const char* half : {">2.5<", ">7.5<", ">12.5<", ">17.5<"})
    EXPECT_EQ(svg.find(half), std::string::npos) << "a tick between whole rounds: " << half;
  const std::string html = read_text(root / "out/tiny/report.html");
  EXPECT_EQ(html.find("<tr class=\"reference\">"), std::string::npos) << "another protocol";
  EXPECT_NE(
      html.find("made-up numbers is not shown beside this run: it was measured with folds 12, "
                "images_per_fold 50, rounds 50 (this run: folds 2, images_per_fold 3, rounds 20)"),
      std::string::npos);
  // Two folds cannot make any lead significant: every column's leader carries a dagger,
  // as in table.md.
  const std::string md = read_text(root / "out/tiny/table.md");
  ASSERT_NE(md.find("†"), std::string::npos);
  EXPECT_NE(html.find("†"), std::string::npos);
  EXPECT_NE(html.find("&dagger;: the best of its column"), std::string::npos);
  fs::remove_all(root);
}

}  // namespace
