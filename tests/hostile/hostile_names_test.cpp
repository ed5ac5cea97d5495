// SPDX-License-Identifier: MIT
// Names that become paths: every configuration name is one folder below the output
// directory (curio/engine/config/path_names.hpp), two names on one folder are refused before any
// work, and a slot's `path:` is resolved once, against the experiment file's folder, from
// any working directory. A key given twice is refused (the run and its record would
// disagree).
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::write;

class HostileNames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { root_ = curio::testing::suite_root("hostile_names"); }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  /// A tiny experiment with the given dataset name, experiment name and policy lines.
  static std::string experiment(const std::string& dataset, const std::string& name,
                                const std::string& policies) {
    return "schema_version: 1\nexperiment: " + name +
           "\nseed: 5\n"
           "datasets:\n  " +
           dataset + ": {path: " + (root_ / "data").string() +
           ", generate: {split: standard, subset: test, count: 4, width: 120, height: 80}}\n"
           "evaluate: [" +
           dataset +
           "]\n"
           "protocol: {folds: 1, images_per_fold: 3, rounds: 3, recall_at: [1, 3]}\n"
           "vision: {type: blind}\npolicies:\n" +
           policies;
  }
  /// Runs curio-run on `yaml` written to `file`, from the working directory `cwd`.
  static curio::testing::Outcome run_in(const fs::path& cwd, const fs::path& file,
                                        const std::string& yaml, const std::string& args = "") {
    write(file, yaml);
    const std::string cmd = "cd " + q(cwd) + " && " + std::string(CURIO_TEST_BIN_DIR) +
                            "/curio-run " + q(fs::relative(file, cwd)) + " --quiet " + args;
    const auto r = curio::testing::run_command(cmd, root_ / ".io");
    return {r.exit_code, r.all()};
  }
  static fs::path root_;
};
fs::path HostileNames::root_;

TEST_F(HostileNames, LabelsThatShareAFolderAreRefusedBeforeAnyWork) {
  const std::pair<std::string, std::string> cases[] = {
      {"  - {label: E+C, type: entropy_context}\n  - {label: E C, type: entropy}\n", "e_c"},
      {"  - {label: Random, type: random}\n  - {label: random, type: entropy}\n", "random"},
      {"  - {type: random}\n  - {label: RANDOM!, type: entropy}\n", "random"},
  };
  int i = 0;
  for (const auto& [policies, folder] : cases) {
    const fs::path dir = root_ / ("labels" + std::to_string(i++));
    const auto r = run_in(dir, dir / "exp.yaml", experiment("ds", "labels", policies),
                          "--set output_dir=" + q(dir / "out"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("would share the results folder '" + folder + "'"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("exp.yaml:"), std::string::npos) << r.out;  // located
    EXPECT_FALSE(fs::exists(dir / "out")) << "nothing may be written";
  }
}

TEST_F(HostileNames, ADatasetNameIsOneFolderOrRefused) {
  const std::string bad[] = {"'../../../../escape_ds'",
                             "'/tmp/absolute_ds'",
                             "'..'",
                             "'.'",
                             "'a/b'",
                             "'a\\\\b'",
                             "\"new\\nline\"",
                             "'-rf'"};
  const fs::path dir = root_ / "datasets";
  for (const std::string& name : bad) {
    const auto r = run_in(dir, dir / "exp.yaml",
                          experiment(name, "escape", "  - {label: Random, type: random}\n"),
                          "--set output_dir=" + q(dir / "out"));
    EXPECT_EQ(r.code, 1) << name << ": " << r.out;
    EXPECT_NE(r.out.find("dataset name"), std::string::npos) << name << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / "out")) << name;
    EXPECT_FALSE(fs::exists(root_.parent_path() / "escape_ds")) << name;
    EXPECT_FALSE(fs::exists("/tmp/absolute_ds")) << name;
  }
}

TEST_F(HostileNames, AnExperimentNameIsOneFolderOrRefused) {
  const fs::path dir = root_ / "experiments";
  for (const std::string name : {"'.'", "'..'", "\"two\\nlines\"", "'../up'", "''"}) {
    const auto r =
        run_in(dir, dir / "exp.yaml", experiment("ds", name, "  - {label: Random, type: random}\n"),
               "--set output_dir=" + q(dir / "out"));
    EXPECT_EQ(r.code, 1) << name << ": " << r.out;
    EXPECT_NE(r.out.find("experiment"), std::string::npos) << name << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / "out")) << name;
  }
}

TEST_F(HostileNames, ARepeatedKeyIsRefusedWithBothPlaces) {
  // yaml-cpp keeps both: the run would read the first value and its record the last.
  const fs::path dir = root_ / "dupkeys";
  std::string yaml = experiment("ds", "dup", "  - {label: Random, type: random}\n");
  yaml.replace(yaml.find("seed: 5\n"), 8, "seed: 2018\nseed: 5\n");
  const auto top = run_in(dir, dir / "exp.yaml", yaml, "--set output_dir=" + q(dir / "out"));
  EXPECT_EQ(top.code, 1) << top.out;
  EXPECT_NE(top.out.find("exp.yaml:4:1: duplicate key 'seed' (first at line 3, column 1)"),
            std::string::npos)
      << top.out;
  // Inside a flow mapping too.
  std::string nested = experiment("ds", "dup", "  - {label: Random, type: random, label: R}\n");
  const auto inner = run_in(dir, dir / "exp.yaml", nested, "--set output_dir=" + q(dir / "out"));
  EXPECT_EQ(inner.code, 1) << inner.out;
  EXPECT_NE(inner.out.find("duplicate key 'label'"), std::string::npos) << inner.out;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(HostileNames, APluginPathIsResolvedOnceFromAnyWorkingDirectory) {
  // proj/exp/mine.yaml loads proj/plug/mine.so as '../plug/mine.so'.
  const fs::path proj = root_ / "work" / "proj";
  fs::create_directories(proj / "plug");
  fs::copy_file(FIXTURE_GOOD_POLICY, proj / "plug" / "mine.so",
                fs::copy_options::overwrite_existing);
  const std::string yaml = experiment("ds", "mine", "  - {label: Mine, path: ../plug/mine.so}\n");
  const fs::path other = root_ / "work" / "elsewhere" / "deeper";
  fs::create_directories(other);
  for (const fs::path& cwd : {proj, proj / "exp", other, fs::path("/")}) {
    const auto r = run_in(cwd, proj / "exp" / "mine.yaml", yaml,
                          "--force --set output_dir=" + q(root_ / "work" / "out"));
    EXPECT_EQ(r.code, 0) << "from " << cwd << ": " << r.out;
    EXPECT_TRUE(fs::exists(root_ / "work" / "out" / "mine" / "mine" / "ds" / "fold_00.csv"))
        << "from " << cwd;
  }
}

}  // namespace
