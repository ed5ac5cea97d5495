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
  const fs::path root = fs::temp_directory_path() / ("curio_report_html_" + std::to_string(::getpid()));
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
  fs::remove_all(root);
}

}  // namespace
