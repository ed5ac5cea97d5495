// SPDX-License-Identifier: MIT
// End to end: the curio-run tool on a tiny experiment (formats, determinism, errors).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;

using curio::testing::read_text;

// curio-run's messages go to stderr and its results to files: tests read both streams.
struct Result {
  int code = 0;
  std::string output;
};

Result run(const std::string& args) {
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-run " + args,
      fs::temp_directory_path() / ("curio_run_test_io_" + std::to_string(::getpid())));
  return {r.exit_code, r.all()};
}

std::string slurp(const fs::path& p) { return read_text(p); }

class CurioRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_run_test_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string tiny() {
    return std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml";
  }
  static std::string common(const std::string& out) {
    return " --quiet --set datasets.tiny.path=" + (root_ / "data").string() +
           " --set output_dir=" + (root_ / out).string();
  }
  static fs::path root_;
};
fs::path CurioRunTest::root_;

// A sweep runs the experiment once per value, each into its own results directory, and
// tables the metric; a parameter that only Entropy+Context reads leaves Random unchanged.
TEST_F(CurioRunTest, ASweepRunsEveryValueAndTablesThem) {
  const std::string sweep =
      std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/sweep_tiny.yaml";
  const Result r = run(sweep + common("sw"));
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path out = root_ / "sw" / "sweep_tiny";
  for (const char* run_dir : {"min_context_0.2", "min_context_0.9"})
    EXPECT_TRUE(fs::exists(out / run_dir / "summary.json")) << run_dir;
  const auto table = nlohmann::json::parse(slurp(out / "sweep.json"));
  EXPECT_EQ(table["key"], "policies.1.params.min_context");
  EXPECT_EQ(table["metric"], "R@5");
  ASSERT_EQ(table["rows"].size(), 2u);
  const auto& random = table["rows"][0];
  EXPECT_EQ(random["policy"], "Random");
  EXPECT_EQ(random["mean"][0], random["mean"][1]) << "Random does not read min_context";
  const auto& ec = table["rows"][1];
  EXPECT_EQ(ec["policy"], "Entropy+Context");
  const size_t best = ec["mean"][0].get<double>() >= ec["mean"][1].get<double>() ? 0 : 1;
  EXPECT_EQ(ec["best"], table["values"][best]);
  const std::string md = slurp(out / "sweep.md");
  EXPECT_NE(md.find("| Entropy+Context | tiny |"), std::string::npos) << md;
  // Never on a test split.
  const Result test_split =
      run(sweep + common("sw_test") + " --set datasets.tiny.generate.subset=test");
  EXPECT_EQ(test_split.code, 1) << test_split.output;
  EXPECT_NE(test_split.output.find("a sweep chooses on validation data, but evaluated dataset "
                                   "'tiny' is the test subset"),
            std::string::npos)
      << test_split.output;
  EXPECT_FALSE(fs::exists(root_ / "sw_test"));
}

TEST_F(CurioRunTest, WritesEveryResultFile) {
  const Result r = run(tiny() + common("a"));
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path out = root_ / "a" / "tiny";
  for (const char* f :
       {"manifest.json", "summary.json", "table.md", "table.tex", "random/tiny/fold_00.csv",
        "random/tiny/fold_01.csv", "random/tiny/fold_00_recognition.csv",
        "random/tiny/fold_00_bound.csv", "entropy_context/tiny/fold_01.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  const std::string csv = slurp(out / "random/tiny/fold_00.csv");
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(
      header,
      "fold,image,dataset_index,num_objects,round,played,target,concept,reference,hops,answer_kind,"
      "recall,reward,known_bottom_up,known_top_down,correct_bottom_up,correct_top_down,"
      "question,answer");
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 3 * 6);  // 3 images x rounds 0..5

  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["schema_version"], 1);
  std::set<std::string> metrics;
  for (const auto& e : summary["results"]) {
    metrics.insert(e["metric"].get<std::string>());
    for (const char* key : {"policy", "split", "metric", "mean", "std", "ci95", "n"})
      EXPECT_TRUE(e.contains(key)) << key;
    EXPECT_EQ(e["n"], 2);
  }
  EXPECT_EQ(metrics,
            (std::set<std::string>{"R@1", "R@5", "AUC", "VR@final", "bound R@1", "bound R@5",
                                   "bound AUC", "blind bound R@1", "blind bound R@5",
                                   "blind bound AUC", "share R@1", "share R@5"}));
  // The bound holds: no policy's recall exceeds its own bound at any K (blind vision, so
  // every round-0 memory is uniform and the bound is exact).
  for (const auto& e : summary["results"]) {
    const std::string m = e["metric"];
    if (m.rfind("share ", 0) != 0) continue;
    for (double v : e["values"]) {
      EXPECT_LE(v, 1.0) << e["policy"] << " " << m;
    }
  }
  EXPECT_NE(slurp(out / "table.md").find("| Question bound (blind) |"), std::string::npos);
  for (const auto& c : summary["comparisons"])
    EXPECT_EQ(c["metric"].get<std::string>().find("bound"), std::string::npos) << c;

  const auto manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  EXPECT_EQ(manifest["experiment"], "tiny");
  EXPECT_EQ(manifest["seed"], 5);
  EXPECT_EQ(manifest["plugins"]["policies"][0]["name"], "random");
  EXPECT_EQ(manifest["plugins"]["policies"][0]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(manifest["config"]["protocol"]["rounds"], 5);
  // Typed, and with the defaults the run used (the file gives no threshold_floor).
  EXPECT_TRUE(manifest["config"]["protocol"]["threshold_floor"].is_number_float());
  EXPECT_EQ(manifest["config"]["vision_training"]["enabled"], true);
  EXPECT_EQ(manifest["plugins"]["policies"][1]["params"]["min_context"].type(),
            nlohmann::json::value_t::number_float)
      << "a plug-in's params as its declared types hold them";
  EXPECT_TRUE(fs::exists(root_ / "data" / "scenes.json"))
      << "the dataset was rendered on first use";
}

TEST_F(CurioRunTest, ReportRedrawsFromFilesAlone) {
  ASSERT_EQ(run(tiny() + common("r")).code, 0);
  const fs::path out = root_ / "r" / "tiny";
  for (const char* f : {"recall_vs_round_tiny.png", "recall_vs_round_tiny.svg", "report.html"})
    ASSERT_TRUE(fs::exists(out / f)) << f;
  const std::string table = slurp(out / "table.md");
  const std::string svg = slurp(out / "recall_vs_round_tiny.svg");
  EXPECT_NE(svg.find("Entropy+Context (n=2)"), std::string::npos);
  fs::remove(out / "table.md");
  fs::remove(out / "recall_vs_round_tiny.svg");
  const std::string report =
      std::string(CURIO_TEST_BIN_DIR) + "/curio-report " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(report.c_str()), 0);
  EXPECT_EQ(slurp(out / "table.md"), table);
  EXPECT_EQ(slurp(out / "recall_vs_round_tiny.svg"), svg);
  const std::string bad = std::string(CURIO_TEST_BIN_DIR) + "/curio-report " +
                          (root_ / "nothing").string() + " 2> /dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

TEST_F(CurioRunTest, SameSeedSameBytesAtAnyThreadCount) {
  ASSERT_EQ(run(tiny() + common("t1") + " --threads 1").code, 0);
  ASSERT_EQ(run(tiny() + common("t2") + " --threads 2").code, 0);
  for (const char* f :
       {"random/tiny/fold_00.csv", "random/tiny/fold_01.csv", "entropy_context/tiny/fold_00.csv",
        "entropy_context/tiny/fold_01.csv", "summary.json"})
    EXPECT_EQ(slurp(root_ / "t1/tiny" / f), slurp(root_ / "t2/tiny" / f)) << f;
  ASSERT_EQ(run(tiny() + common("s9") + " --set seed=9").code, 0);
  EXPECT_NE(slurp(root_ / "t1/tiny/random/tiny/fold_00.csv"),
            slurp(root_ / "s9/tiny/random/tiny/fold_00.csv"));
}

// Round-0 recall of every image of one policy's folds (what f_v alone wrote).
double mean_round0_recall(const fs::path& dir) {
  double sum = 0;
  int n = 0;
  for (const char* f : {"fold_00.csv", "fold_01.csv"}) {
    std::istringstream lines(slurp(dir / f));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) {
      std::vector<std::string> cells;
      std::stringstream ss(line);
      for (std::string c; cells.size() < 12 && std::getline(ss, c, ',');) cells.push_back(c);
      if (cells.size() == 12 && cells[4] == "0") sum += std::stod(cells[11]), ++n;
    }
  }
  return n ? sum / n : -1;
}

TEST_F(CurioRunTest, PretrainedVisionStartsEveryFoldWithBeliefs) {
  const std::string vision = " --set vision.type=clevr_features --set 'policies=[{type: random}]'";
  ASSERT_EQ(run(tiny() + common("p0") + vision).code, 0);
  const Result r = run(tiny() + common("p1") + vision +
                       " --set 'pretrain={dataset: tiny, steps: 100, learning_rate: 0.003}'");
  ASSERT_EQ(r.code, 0) << r.output;
  // A fresh visual system writes almost nothing at round 0 (a random head is rarely over
  // the threshold, and then mostly wrong); one trained on the true labels recognises most
  // of these very images.
  const double fresh = mean_round0_recall(root_ / "p0/tiny/random/tiny");
  const double pretrained = mean_round0_recall(root_ / "p1/tiny/random/tiny");
  EXPECT_GE(fresh, 0.0);
  EXPECT_LT(fresh, 0.1);
  EXPECT_GT(pretrained, 0.5);
  const auto manifest = nlohmann::json::parse(slurp(root_ / "p1/tiny/manifest.json"));
  EXPECT_NE(manifest.dump().find("pretrain"), std::string::npos);

  // A visual system with no state cannot start pre-trained: one line, nothing written.
  const Result blind = run(tiny() + common("p2") + " --set 'pretrain={dataset: tiny}'");
  EXPECT_EQ(blind.code, 1);
  EXPECT_NE(blind.output.find("vision_pretraining: vision plug-in 'blind' saves no state"),
            std::string::npos)
      << blind.output;
  EXPECT_FALSE(fs::exists(root_ / "p2"));
}

TEST_F(CurioRunTest, FitToDataShrinksFoldsToASmallDataset) {
  // 6 images, 4 folds x 3 asked: 1 image per fold, said on stderr and in the manifest.
  const Result r =
      run(tiny() + common("fit") + " --set protocol.folds=4 --set protocol.fit_to_data=true");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto manifest = nlohmann::json::parse(slurp(root_ / "fit/tiny/manifest.json"));
  EXPECT_EQ(manifest["datasets"][0]["images_per_fold"], 1);
  std::istringstream lines(slurp(root_ / "fit/tiny/random/tiny/fold_03.csv"));
  int rows = -1;  // the header
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 1 * 6);  // 1 image x rounds 0..5
}

TEST_F(CurioRunTest, HelpAndVersion) {
  const Result h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("--list-plugins"), std::string::npos);
  EXPECT_NE(h.output.find("--set"), std::string::npos);
  EXPECT_EQ(run("--version").code, 0);
}

TEST_F(CurioRunTest, ListPluginsShowsTheShippedOnes) {
  const Result r = run("--list-plugins --verbose");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name :
       {"random", "entropy", "entropy_context", "belief_greedy", "clevr", "blind"})
    EXPECT_NE(r.output.find(std::string(" ") + name + " "), std::string::npos) << name;
  EXPECT_NE(r.output.find("params.reading (string, default optimistic)"), std::string::npos);
}

TEST_F(CurioRunTest, BadInputGivesOneLineAndExitCode1) {
  const Result missing = run((root_ / "nope.yaml").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(missing.output,
            "curio-run: " + (root_ / "nope.yaml").string() + ": cannot open file\n");

  const Result bad_policy = run(tiny() + common("x") + " --set policies.0.type=entopy");
  EXPECT_EQ(bad_policy.code, 1);
  EXPECT_NE(bad_policy.output.find("no policy named 'entopy'; available: "), std::string::npos)
      << bad_policy.output;
  EXPECT_NE(bad_policy.output.find("(did you mean 'entropy'?)"), std::string::npos);

  const Result bad_param = run(tiny() + common("x") + " --set policies.1.params.min_contxt=1");
  EXPECT_EQ(bad_param.code, 1);
  EXPECT_NE(bad_param.output.find("unknown key 'min_contxt' in 'policies[1].params'; did you mean "
                                  "'min_context'? (known keys: "
                                  "context_floor, min_context, question_vision, skip_refused)"),
            std::string::npos)
      << bad_param.output;

  const Result too_few = run(tiny() + common("x") + " --set protocol.folds=3");
  EXPECT_EQ(too_few.code, 1);
  EXPECT_NE(
      too_few.output.find("dataset 'tiny' has 6 images, but protocol needs 3 folds x 3 images"),
      std::string::npos)
      << too_few.output;
  EXPECT_FALSE(fs::exists(root_ / "x")) << "nothing may be written for a rejected experiment";
}

}  // namespace
