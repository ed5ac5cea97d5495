// SPDX-License-Identifier: MIT
// The second hostile round (issue 22): loose configuration values, damaged result files,
// a full disk and the temporaries a killed writer leaves. Each case must fail with a
// located one-line message and write nothing that a later step could summarise.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::read_text;
using curio::testing::snapshot;
using curio::testing::write;

class HostileResults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = curio::testing::suite_root("hostile_results");
    // One finished run that the damage tests copy.
    const auto r = run(q(tiny_file()) + out("good"));
    ASSERT_EQ(r.code, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path tiny_file() {
    return fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml";
  }
  static std::string out(const std::string& name) {
    return " --quiet --set datasets.tiny.path=" + q(root_ / "data") +
           " --set output_dir=" + q(root_ / name);
  }
  static curio::testing::Outcome run(const std::string& args) {
    return curio::testing::run_tool("curio-run", args, root_);
  }
  static curio::testing::Outcome report(const fs::path& dir, const std::string& args = "") {
    return curio::testing::run_tool("curio-report", q(dir) + " --no-plots" + args, root_);
  }
  /// A copy of the finished run to damage.
  static fs::path copy_of_good(const std::string& name) {
    const fs::path d = root_ / name;
    fs::remove_all(d);
    fs::create_directories(d);
    fs::copy(root_ / "good", d, fs::copy_options::recursive);
    return d / "tiny";
  }
  static fs::path root_;
};
fs::path HostileResults::root_;

void expect_refused(const curio::testing::Outcome& r, const std::string& needle,
                    const std::string& what) {
  EXPECT_EQ(r.code, 1) << what << ": " << r.out;
  EXPECT_NE(r.out.find(needle), std::string::npos) << what << ": " << r.out;
}

// Values yaml-cpp reads but curio must not: each is refused at its place in the file.
TEST_F(HostileResults, LooseValuesAreRefusedWithTheirPlace) {
  const std::string base = read_text(tiny_file());
  const std::pair<std::string, std::string> edits[] = {
      {"seed: \"12\"\n", "seed: expected an integer, got the quoted string '12'"},
      {"seed: ~\n", "seed: expected an integer, got nothing"},
      {"seed:\n", "seed: expected an integer, got nothing"},
      {"seed: !!int 12\n", "explicit YAML tag 'tag:yaml.org,2002:int' is not supported"},
      {"seed: !custom 12\n", "explicit YAML tag '!custom' is not supported"},
      {"seed: 5\n---\nseed: 6\n", "a second YAML document"},
      {"output_dir: \"\"\n", "output_dir: is empty"},
      {"vision_training: {learning_rate: .inf}\n",
       "vision_training.learning_rate: expected a finite number, got '.inf'"},
      {"vision_training: {learning_rate: 1e300}\n",
       "vision_training.learning_rate: must lie in (0, 1], got 1e300"},
      {"vision_training: {enabled: \"no\"}\n",
       "vision_training.enabled: expected true or false, got the quoted string 'no'"},
  };
  int i = 0;
  for (const auto& [edit, needle] : edits) {
    // The edit replaces the file's seed line (or is added after it).
    std::string yaml = std::regex_replace(base, std::regex("seed: 5\n"),
                                          edit.rfind("seed", 0) == 0 ? edit : "seed: 5\n" + edit);
    const fs::path file = root_ / "loose" / ("e" + std::to_string(i++) + ".yaml");
    write(file, yaml);
    const auto r = run(q(file) + " --quiet --set datasets.tiny.path=" + q(root_ / "data"));
    expect_refused(r, needle, edit);
    EXPECT_NE(r.out.find(file.filename().string() + ":"), std::string::npos)
        << edit << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  const std::pair<std::string, std::string> sets[] = {
      {"--set protocol.threshold_floor=2",
       "threshold_floor: must lie in [0, 1] (a probability), got 2"},
      {"--set protocol.threshold_floor=-5", "threshold_floor: must lie in [0, 1]"},
      {"--set protocol.threshold_floor=.inf", "threshold_floor=.inf: expected a finite number"},
      {"--set 'protocol.recall_at=[5, 5]'", "recall_at: 5 is listed twice"},
      {"--set 'evaluate=[tiny, tiny]'", "evaluate: 'tiny' is listed twice"},
      {"--set output_dir=", "output_dir: is empty"},
      {"--set pretrain.learning_rate=2 --set pretrain.dataset=tiny",
       "pretrain.learning_rate: must lie in (0, 1]"},
  };
  for (const auto& [args, needle] : sets) {
    const auto r = run(q(tiny_file()) + " --quiet --set datasets.tiny.path=" + q(root_ / "data") +
                       " --set output_dir=" + q(root_ / "loose_out") + " " + args);
    expect_refused(r, needle, args);
  }
  EXPECT_FALSE(fs::exists(root_ / "loose_out")) << "a refused configuration writes nothing";
  const auto ask =
      curio::testing::run_tool("curio-ask", "--seed -1 --tty --data " + q(root_ / "data"), root_);
  EXPECT_NE(ask.code, 0) << ask.out;
  EXPECT_NE(ask.out.find("expected an integer >= 0, got '-1'"), std::string::npos) << ask.out;
}

// A fold file cut at a row boundary, one with its header only, a missing recognition
// file: --resume, curio-report and --recompute refuse each, naming the file.
TEST_F(HostileResults, DamagedFoldFilesAreRefusedNotSummarised) {
  struct Damage {
    std::string name, needle;
    void (*apply)(const fs::path& unit);
  };
  const Damage damages[] = {
      {"cut", "fold_00.csv: incomplete: it holds 2 images",
       [](const fs::path& u) {
         std::string csv = read_text(u / "fold_00.csv");
         // Drop the last image's rows: a cut exactly at a row boundary.
         for (int k = 0; k < 6; ++k) csv.erase(csv.rfind('\n', csv.size() - 2) + 1);
         write(u / "fold_00.csv", csv);
       }},
      {"row", "fold_00.csv: incomplete: it holds",
       [](const fs::path& u) {
         std::string csv = read_text(u / "fold_00.csv");
         csv.erase(csv.rfind('\n', csv.size() - 2) + 1);  // one row short
         write(u / "fold_00.csv", csv);
       }},
      {"header", "fold_00.csv: incomplete: it holds 0 images",
       [](const fs::path& u) {
         const std::string csv = read_text(u / "fold_00.csv");
         write(u / "fold_00.csv", csv.substr(0, csv.find('\n') + 1));
       }},
      {"recognition", "fold_00_recognition.csv: missing beside fold_00.csv",
       [](const fs::path& u) { fs::remove(u / "fold_00_recognition.csv"); }},
  };
  for (const Damage& d : damages) {
    const fs::path dir = copy_of_good("damaged_" + d.name);
    d.apply(dir / "random" / "tiny");
    const auto before = read_text(dir / "summary.json");
    expect_refused(report(dir), d.needle, d.name + " (curio-report)");
    expect_refused(report(dir, " --recompute"), d.needle, d.name + " (--recompute)");
    const auto resumed =
        run(q(tiny_file()) + out(dir.parent_path().filename().string()) + " --resume");
    expect_refused(resumed, d.needle, d.name + " (--resume)");
    EXPECT_NE(resumed.out.find(" and run curio-run --resume to recompute that fold"),
              std::string::npos)
        << resumed.out;
    EXPECT_EQ(read_text(dir / "summary.json"), before) << d.name << ": summary.json was rewritten";
  }
  // The advice works: without the damaged fold, --resume recomputes it to the same bytes.
  const fs::path dir = copy_of_good("damaged_repaired");
  fs::remove(dir / "random" / "tiny" / "fold_00.csv");
  ASSERT_EQ(run(q(tiny_file()) + out("damaged_repaired") + " --resume").code, 0);
  EXPECT_EQ(read_text(dir / "summary.json"), read_text(root_ / "good" / "tiny" / "summary.json"));
}

TEST_F(HostileResults, AHandEditedSummaryIsRefusedAndRecomputeRestoresIt) {
  const fs::path dir = copy_of_good("edited");
  const std::string good = read_text(dir / "summary.json");
  auto summary = nlohmann::json::parse(good);
  summary["results"][0]["mean"] = 0.999;  // in range, but not the mean of its folds
  write(dir / "summary.json", summary.dump(2) + "\n");
  expect_refused(report(dir), "disagrees with its per-fold values", "edited mean");
  const auto fixed = report(dir, " --recompute");
  EXPECT_EQ(fixed.code, 0) << fixed.out;
  EXPECT_EQ(read_text(dir / "summary.json"), good);
}

TEST_F(HostileResults, ReportWritesOnlyIntoDirectoriesCurioOwns) {
  const fs::path dir = copy_of_good("unowned");
  fs::remove(dir / ".curio-owner");
  fs::remove(dir / "table.md");
  expect_refused(report(dir), "curio-report writes only into directories that curio owns",
                 "no marker");
  EXPECT_FALSE(fs::exists(dir / "table.md"));
}

TEST_F(HostileResults, ResumeRemovesTheTemporariesOfAKilledWriter) {
  const fs::path dir = copy_of_good("temporaries");
  const fs::path stale = dir / "random" / "tiny" / "fold_01.csv.tmp.4242";
  const fs::path keep = dir / "random" / "tiny" / "notes.tmp.txt";  // not a writer's temporary
  write(stale, "half a fold");
  write(keep, "mine");
  const auto r = run(q(tiny_file()) + out("temporaries") + " --resume");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(keep));
}

// A results folder on a 256 KiB file system that is nearly full: the message says the disk
// is full and names the file, and no temporary file stays. Needs a private mount namespace
// (root or user namespaces); skipped where there is none.
TEST_F(HostileResults, AFullDiskSaysSoAndLeavesNoTemporaries) {
  const fs::path mnt = root_ / "small_fs";
  fs::create_directories(mnt);
  const std::string probe = "unshare --mount --map-root-user sh -c " +
                            q("mount -t tmpfs -o size=256k tmpfs " + mnt.string()) + " 2>&1";
  if (curio::testing::run_command(probe, root_ / ".io").exit_code != 0)
    GTEST_SKIP() << "no private tmpfs mount here";
  // Fill all but 6 pages: the run starts, and the disk fills while it writes its folds.
  const std::string script =
      "mount -t tmpfs -o size=256k tmpfs " + q(mnt) + " && " + "head -c 237000 /dev/zero > " +
      q(mnt / "filler") + " && " + std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
      q(tiny_file()) + " --quiet --threads 1" + " --set datasets.tiny.path=" + q(root_ / "data") +
      " --set output_dir=" + q(mnt / "out") + "; echo exit=$?; find " + q(mnt) +
      " -name '*.tmp.*' | sed 's/^/left: /'";
  const auto r = curio::testing::run_command("unshare --mount --map-root-user sh -c " + q(script),
                                             root_ / ".io");
  const std::string all = r.all();
  EXPECT_EQ(all.find("exit=0"), std::string::npos) << all;
  EXPECT_NE(all.find("No space left on device (the disk or quota is full)"), std::string::npos)
      << all;
  EXPECT_NE(all.find(mnt.string() + "/out"), std::string::npos) << "names the path: " << all;
  EXPECT_EQ(all.find("left: "), std::string::npos) << "temporaries stayed: " << all;
  EXPECT_EQ(all.find("no output"), std::string::npos) << all;
}

}  // namespace
