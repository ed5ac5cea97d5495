// SPDX-License-Identifier: MIT
// Unit under test: the curio-vision tool (probe and features), run as a separate process on
// tiny datasets the test renders with curio's own renderer.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "support/tool_runner.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/data/generate.hpp>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(CURIO_TEST_BIN_DIR) + "/curio-vision";

std::string slurp(const fs::path& p) { return curio::testing::read_text(p); }

std::string quote(const std::string& s) { return curio::testing::shell_quote(s); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

/// A scratch directory per process; the tool's error paths need nothing else.
class CurioVisionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_vision_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override { ASSERT_TRUE(fs::exists(kTool)) << kTool << " is not built"; }

  using Result = curio::testing::ToolResult;

  /// Runs the tool with `args` (already shell-quoted), capturing stdout and stderr. Plug-ins
  /// come from this build tree only.
  static Result run(const std::string& args) {
    return curio::testing::run_command(
        "CURIO_PLUGIN_PATH=" + quote(CURIO_TEST_PLUGIN_DIR) + " " + quote(kTool) + " " + args,
        root_);
  }

  static fs::path root_;
};
fs::path CurioVisionTest::root_;

/// Tiny rendered train and test datasets (rendering is the slow part: once per process, 40
/// train and 20 test images at 240 x 160).
class CurioVisionProbeTest : public CurioVisionTest {
 protected:
  static void SetUpTestSuite() {
    CurioVisionTest::SetUpTestSuite();
    curio::GenerateSpec spec;
    spec.split = "standard";
    spec.seed = 3;
    spec.width = 240;
    spec.height = 160;
    spec.subset = "train";
    spec.count = 40;
    curio::generate_dataset(spec, (root_ / "train").string());
    spec.subset = "test";
    spec.count = 20;
    curio::generate_dataset(spec, (root_ / "test").string());
  }

  static std::string probe_args(const std::string& vision, const std::string& extra = "") {
    return "probe --vision " + vision + " --train " + quote((root_ / "train").string()) +
           " --test " + quote((root_ / "test").string()) + " --steps 100 --hidden 32 --cache-dir " +
           quote((root_ / "cache").string()) + extra;
  }

  /// Objects in a dataset's scene file.
  static int objects_in(const fs::path& dir) {
    const auto j = nlohmann::json::parse(slurp(dir / "scenes.json"));
    int n = 0;
    for (const auto& s : j["scenes"]) n += static_cast<int>(s["objects"].size());
    return n;
  }

  static std::map<std::string, nlohmann::json> parse_probe(const std::string& out) {
    std::map<std::string, nlohmann::json> by_concept;
    for (const std::string& line : lines_of(out)) {
      const nlohmann::json j = nlohmann::json::parse(line);
      by_concept[j.at("concept").get<std::string>()] = j;
    }
    return by_concept;
  }
};

TEST_F(CurioVisionProbeTest, ProbeReportsEveryConceptWellAboveChanceAndCachesFeatures) {
  const Result r = run(probe_args("clevr_features", " --log-level info"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  const auto by_concept = parse_probe(r.out);
  // Standard: size 2 states, color 6, material 2, shape 3. Chance is 1/n (or the majority
  // share, at most about 0.6 here); these bars are far above both even with 40 images.
  const std::map<std::string, double> bar{
      {"size", 0.9}, {"color", 0.85}, {"material", 0.85}, {"shape", 0.8}};
  const int n = objects_in(root_ / "test");
  for (const auto& [concept_name, minimum] : bar) {
    ASSERT_EQ(by_concept.count(concept_name), 1u) << concept_name << " missing in\n" << r.out;
    const nlohmann::json& j = by_concept.at(concept_name);
    EXPECT_EQ(j.at("n").get<int>(), n) << concept_name;
    EXPECT_EQ(j.at("train_n").get<int>(), objects_in(root_ / "train")) << concept_name;
    const double acc = j.at("accuracy").get<double>();
    EXPECT_GE(acc, minimum) << concept_name;
    EXPECT_LE(acc, 1.0) << concept_name;
  }
  // The line format of the docs: {"concept": "size", "accuracy": ..., "n": ...}.
  EXPECT_EQ(lines[0].rfind("{\"concept\": \"size\", \"accuracy\": ", 0), 0u) << lines[0];
  EXPECT_NE(r.err.find("features cached in"), std::string::npos) << r.err;

  // A second run reads both datasets' features from the cache and prints the same lines.
  const Result again = run(probe_args("clevr_features", " --log-level info"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, r.out);
  EXPECT_NE(again.err.find("loaded from"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("features cached in"), std::string::npos) << again.err;
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(root_ / "cache"))
    files += e.is_regular_file() && e.path().extension() == ".feat";
  EXPECT_EQ(files, 2);
}

TEST_F(CurioVisionProbeTest, AridFeaturesRunThroughTheSameProbe) {
  const Result r = run(probe_args("arid_features", " --no-cache"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto by_concept = parse_probe(r.out);
  ASSERT_EQ(by_concept.size(), 4u) << r.out;
  // Photo features on renders: weaker, but far from guessing on colour.
  EXPECT_GE(by_concept.at("color").at("accuracy").get<double>(), 0.6);
}

TEST_F(CurioVisionProbeTest, FeaturesCommandReportsTiming) {
  const Result r =
      run("features --vision clevr_features --no-cache --data " + quote((root_ / "test").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(lines_of(r.out).at(0));
  EXPECT_EQ(j.at("images").get<int>(), 20);
  EXPECT_EQ(j.at("boxes").get<int>(), objects_in(root_ / "test"));
  EXPECT_GT(j.at("seconds").get<double>(), 0.0);
}

TEST_F(CurioVisionTest, HelpExitsZero) {
  const Result top = run("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("probe"), std::string::npos) << top.out;
  const Result sub = run("probe --help");
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_NE(sub.out.find("--train"), std::string::npos) << sub.out;
}

TEST_F(CurioVisionTest, MissingDirectoryIsOneClearLine) {
  const std::string missing = (root_ / "no-such-dataset").string();
  const Result r = run("probe --vision clevr_features --train " + quote(missing) + " --test " +
                       quote((root_ / "test").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto err = lines_of(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_EQ(err[0].rfind("curio-vision: --train: ", 0), 0u) << err[0];
  EXPECT_NE(err[0].find(missing), std::string::npos) << err[0];
}

TEST_F(CurioVisionProbeTest, UnknownPluginAndBadOptionsFail) {
  const Result r = run(probe_args("no_such_vision"));
  EXPECT_EQ(r.exit_code, 1);
  const auto err = lines_of(r.err);
  ASSERT_FALSE(err.empty());
  EXPECT_NE(r.err.find("clevr_features"), std::string::npos)
      << "should list what exists: " << r.err;
  const Result no_args = run("probe --vision clevr_features");
  EXPECT_EQ(no_args.exit_code, 2);  // usage errors (docs/cli.md)
  EXPECT_NE(no_args.err.find("--train"), std::string::npos) << no_args.err;
  const Result bad_hidden = run(probe_args("clevr_features", " --hidden 0"));
  EXPECT_EQ(bad_hidden.exit_code, 2);
  EXPECT_NE(bad_hidden.err.find("hidden"), std::string::npos) << bad_hidden.err;
}

}  // namespace
