// SPDX-License-Identifier: MIT
// Hostile runs of curio-run, curio-report and curio-train: shared and stale output
// directories, re-runs, failing folds, corrupt results and state, bad keys and values.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hostile/hostile_support.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::q;
using curio::testing::read_text;
using curio::testing::snapshot;
using curio::testing::write;

class HostileRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { root_ = curio::testing::suite_root("hostile_run"); }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string tiny() {
    return q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
           " --quiet --set datasets.tiny.path=" + q(root_ / "data");
  }
  static curio::testing::Outcome run(const std::string& args) {
    return curio::testing::run_tool("curio-run", tiny() + " " + args, root_);
  }
  static std::string out(const std::string& name) { return " --set output_dir=" + q(root_ / name); }
  static fs::path root_;
};
fs::path HostileRun::root_;

TEST_F(HostileRun, ASecondWriterIsRefusedAndAStaleLockTakenOver) {
  ASSERT_EQ(run(out("lock")).code, 0);
  const fs::path lock = root_ / "lock" / "tiny" / ".curio.lock";
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  // A live holder: this test process, holding the lock file's flock as a writer does.
  write(lock,
        "pid " + std::to_string(::getpid()) + "\nhost " + host + "\ntool curio-run\nsince X\n");
  const int held = ::open(lock.c_str(), O_RDWR);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  const auto busy = run(out("lock") + " --force");
  EXPECT_EQ(busy.code, 1) << busy.out;
  EXPECT_NE(busy.out.find("is being written by curio-run (pid " + std::to_string(::getpid())),
            std::string::npos)
      << busy.out;
  // curio-report names the writer instead of calling the folder "not a results directory".
  const auto report = curio::testing::run_tool("curio-report", q(root_ / "lock" / "tiny"), root_);
  EXPECT_EQ(report.code, 1) << report.out;
  EXPECT_NE(report.out.find("is being written by curio-run (pid " + std::to_string(::getpid())),
            std::string::npos)
      << report.out;
  // A holder that is gone: its text stays, its flock went with it (here: closed).
  ::close(held);
  const auto stale = run(out("lock") + " --force");
  EXPECT_EQ(stale.code, 0) << stale.out;
  EXPECT_NE(stale.out.find("taking over a stale lock"), std::string::npos) << stale.out;
  EXPECT_FALSE(fs::exists(lock)) << "the lock is released at the end";
}

TEST_F(HostileRun, AReRunNeedsResumeOrForceAndLeavesNoStaleFiles) {
  ASSERT_EQ(run(out("rerun")).code, 0);
  const fs::path dir = root_ / "rerun" / "tiny";
  const auto first = snapshot(dir);
  const auto again = run(out("rerun"));
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.out.find("pass --resume to complete it, --force to replace it"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(snapshot(dir), first);
  // A different configuration cannot be resumed.
  const auto other = run(out("rerun") + " --resume --set seed=6");
  EXPECT_EQ(other.code, 1);
  EXPECT_NE(other.out.find("a different configuration"), std::string::npos) << other.out;
  // A smaller re-run with --force: the dropped policy's folders are gone.
  const auto smaller =
      run(out("rerun") + " --force --set 'policies=[{label: Random, type: random}]'");
  ASSERT_EQ(smaller.code, 0) << smaller.out;
  EXPECT_FALSE(fs::exists(dir / "entropy_context"));
  EXPECT_TRUE(fs::exists(dir / "random" / "tiny" / "fold_01.csv"));
}

TEST_F(HostileRun, ResumeAfterAKilledRunWritesTheSameBytes) {
  ASSERT_EQ(run(out("whole") + " --threads 1").code, 0);
  // A run killed after some folds: here, the folds of one policy removed, as kill -9
  // after they were written leaves them, and a stray temporary file.
  ASSERT_EQ(run(out("cut") + " --threads 1").code, 0);
  const fs::path cut = root_ / "cut" / "tiny";
  fs::remove_all(cut / "entropy_context");
  fs::remove(cut / "summary.json");
  write(cut / "random" / "tiny" / "fold_01.csv.tmp.99999", "half");
  const auto resumed = run(out("cut") + " --resume --threads 2");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  const fs::path whole = root_ / "whole" / "tiny";
  for (const char* f :
       {"summary.json", "table.md", "random/tiny/fold_00.csv", "entropy_context/tiny/fold_01.csv",
        "entropy_context/tiny/fold_01_recognition.csv"})
    EXPECT_EQ(read_text(cut / f), read_text(whole / f)) << f;
}

TEST_F(HostileRun, AllFoldsFailedWritesNoTable) {
  const auto r = run(out("fail") + " --set 'policies=[{label: Broken, path: " +
                     std::string(FIXTURE_THROWS_IN_CHOOSE) + "}]'");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(
      r.out.find("every fold (2) failed; no summary written. The first: Broken on tiny fold 0:"),
      std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(root_ / "fail" / "tiny" / "summary.json"));
  EXPECT_FALSE(fs::exists(root_ / "fail" / "tiny" / "table.md"));
  EXPECT_TRUE(fs::exists(root_ / "fail" / "tiny" / "broken" / "tiny" / "fold_00.error"));
}

TEST_F(HostileRun, AnUnusableOutputDirectoryFailsBeforeAnyFold) {
  write(root_ / "afile", "x");
  const auto r = run("--set output_dir=" + q(root_ / "afile" / "sub"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("is not a directory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("fold"), std::string::npos) << "no fold ran: " << r.out;
}

TEST_F(HostileRun, AnImageOfTheWrongSizeIsRefused) {
  ASSERT_EQ(run(out("size")).code, 0);  // renders root_/data
  const fs::path data = root_ / "wrongsize";
  fs::copy(root_ / "data", data, fs::copy_options::recursive);
  const fs::path first = *fs::directory_iterator(data / "images");
  cv::imwrite(first.string(), cv::Mat(7, 9, CV_8UC3, cv::Scalar(0, 0, 0)));
  const auto r = curio::testing::run_tool(
      "curio-run",
      q(fs::path(CURIO_TEST_SOURCE_DIR) / "tests/data/experiments/tiny.yaml") +
          " --quiet --set datasets.tiny.path=" + q(data) + out("size2"),
      root_);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("is 9 x 7 pixels, but the scene says 120 x 80"), std::string::npos) << r.out;
}

TEST_F(HostileRun, BadKeysAndValuesGetLocatedMessages) {
  const std::pair<std::string, std::string> cases[] = {
      {"--set protocol.folds.x=2", "'protocol.folds' is a value (2), not a mapping"},
      {"--set policies.99999999999999999999.type=random", "is not an index of 'policies'"},
      {"--set datasets.tiny.generate.width=2147483647", "width: expected 16..8192, got 2147483647"},
      {"--set seed=-1", "seed: expected 0..9223372036854775807, got -1"},
      {"--set protocol.rounds=1000000000", "rounds: expected 1..10000, got 1000000000"},
      // An unknown key names the override, not the file it was applied to.
      {"--set protocol.foldz=3",
       "--set protocol.foldz=3: unknown key 'foldz' in 'protocol'; did you mean 'folds'?"},
      {"--set datasets.tiny.generate.widht=3",
       "--set datasets.tiny.generate.widht=3: unknown key 'widht' in 'datasets.tiny.generate'"},
  };
  for (const auto& [args, needle] : cases) {
    const auto r = run(out("keys") + " " + args);
    EXPECT_EQ(r.code, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  EXPECT_FALSE(fs::exists(root_ / "keys"));
  const auto dev = curio::testing::run_tool("curio-run", "/dev/urandom", root_);
  EXPECT_EQ(dev.code, 1) << dev.out;
  EXPECT_NE(dev.out.find("/dev/urandom: not a regular file"), std::string::npos) << dev.out;
}

TEST_F(HostileRun, ReportValidatesWhatItReads) {
  ASSERT_EQ(run(out("rep")).code, 0);
  auto report = [&](const fs::path& dir) {
    return curio::testing::run_tool("curio-report", q(dir), root_);
  };
  const fs::path good = root_ / "rep" / "tiny";
  ASSERT_EQ(report(good).code, 0);
  auto broken = [&](const std::string& name) {
    const fs::path d = root_ / name;
    fs::copy(good, d, fs::copy_options::recursive);
    return d;
  };
  const fs::path missing = broken("rep_missing");
  fs::remove(missing / "random" / "tiny" / "fold_01.csv");
  auto r = report(missing);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("fold_01.csv: missing"), std::string::npos) << r.out;

  const fs::path abc = broken("rep_abc");
  std::string csv = read_text(abc / "random" / "tiny" / "fold_00.csv");
  const size_t second_line = csv.find('\n') + 1;
  csv.replace(second_line, 1, "abc");  // the fold column stays, image becomes abc...
  csv = read_text(abc / "random" / "tiny" / "fold_00.csv");
  const size_t comma = csv.find(',', second_line);
  csv.replace(comma + 1, csv.find(',', comma + 1) - comma - 1, "abc");
  write(abc / "random" / "tiny" / "fold_00.csv", csv);
  r = report(abc);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("fold_00.csv:2:1: column 'image': expected an integer, got 'abc'"),
            std::string::npos)
      << r.out;

  const fs::path big = broken("rep_big");
  auto summary = nlohmann::json::parse(read_text(big / "summary.json"));
  summary["results"][0]["mean"] = 1e308;
  write(big / "summary.json", summary.dump());
  r = report(big);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("mean 1e+308 is outside"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is outside [0, 1]"), std::string::npos) << r.out;
}

}  // namespace

// A plug-in that sets a decimal-comma locale and moves the working directory in the middle
// of a run changes no byte of the results, and the results land where they were asked for.
TEST_F(HostileRun, APluginThatSetsTheLocaleOrMovesTheWorkingDirectoryChangesNothing) {
  // A German locale of its own (glibc's localedef from Debian's locales package), found
  // through LOCPATH, so that the test needs no locale installed system-wide.
  const fs::path locales = root_ / "locales";
  fs::create_directories(locales);
  const auto made = curio::testing::run_command(
      "localedef -i de_DE -f UTF-8 " + q(locales / "de_DE.UTF-8"), root_ / ".localedef");
  ASSERT_TRUE(fs::exists(locales / "de_DE.UTF-8"))
      << "localedef could not build de_DE.UTF-8 (Debian package locales): " << made.all();
  const fs::path cwd = root_ / "state_cwd", elsewhere = root_ / "state_elsewhere";
  fs::create_directories(cwd);
  fs::create_directories(elsewhere);
  auto run_in = [&](const std::string& env, const std::string& name) {
    return curio::testing::run_command(
        "cd " + q(cwd) + " && " + env + " " + std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
            tiny() + " --set output_dir=" + name + " --set 'policies=[{label: P, path: " +
            std::string(FIXTURE_CHANGES_PROCESS_STATE) + "}]'",
        root_ / ".io");
  };
  const auto plain = run_in("LOCPATH=" + q(locales), "plain");
  ASSERT_EQ(plain.exit_code, 0) << plain.all();
  const auto changed =
      run_in("LOCPATH=" + q(locales) +
                 " CURIO_FIXTURE_LOCALE=de_DE.UTF-8 CURIO_FIXTURE_CHDIR=" + q(elsewhere),
             "changed");
  ASSERT_EQ(changed.exit_code, 0) << changed.all();
  EXPECT_NE(changed.all().find("a plug-in changed the C++ global locale"), std::string::npos)
      << changed.all();
  EXPECT_NE(changed.all().find("the working directory"), std::string::npos) << changed.all();
  EXPECT_TRUE(fs::is_empty(elsewhere)) << "results followed the plug-in's chdir";
  const fs::path a = cwd / "plain" / "tiny", b = cwd / "changed" / "tiny";
  ASSERT_TRUE(fs::exists(b / "summary.json")) << changed.all();
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".csv" && e.path().filename() != "summary.json" &&
                                 e.path().filename() != "table.md"))
      continue;
    const fs::path rel = fs::relative(e.path(), a);
    EXPECT_EQ(read_text(e.path()), read_text(b / rel)) << rel;
    ++compared;
  }
  EXPECT_GE(compared, 4);
}

// A label full of markup stays text in every file: one row of table.md, no command of
// table.tex, no formula in a CSV, no tag in report.html.
TEST_F(HostileRun, ALabelOfMarkupStaysTextInEveryFormat) {
  const std::string label = "=cmd|x <b>\\\\input{y}</b> 50%_";
  const auto r =
      run(out("markup") + " --set 'policies=[{label: \"" + label + "\", type: random}]'");
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path dir = root_ / "markup" / "tiny";
  const std::string md = read_text(dir / "table.md");
  const std::string row = md.substr(
      md.find("\n| =cmd") + 1, md.find('\n', md.find("\n| =cmd") + 1) - md.find("\n| =cmd") - 1);
  const std::string header = md.substr(0, md.find('\n'));
  auto cells = [](const std::string& line) {
    int n = 0;
    for (size_t i = 0; i < line.size(); ++i) n += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    return n;
  };
  EXPECT_EQ(cells(row), cells(header)) << md;
  EXPECT_EQ(md.find("<b>"), std::string::npos) << md;
  const std::string tex = read_text(dir / "table.tex");
  EXPECT_EQ(tex.find("\\input{"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\textbackslash{}input\\{y\\}"), std::string::npos) << tex;
  EXPECT_EQ(read_text(dir / "report.html").find("<b>\\input"), std::string::npos);
  // A label with a line break is refused where it enters.
  const auto broken =
      run(out("broken") + " --set 'policies=[{label: \"two\\nlines\", type: random}]'");
  EXPECT_EQ(broken.code, 1) << broken.out;
  EXPECT_NE(broken.out.find("holds a control character"), std::string::npos) << broken.out;
}

// A policy that ends the process mid-fold (exit(0), abort(), a segfault; and, seen by the
// supervisor from outside, _exit(0) and SIGKILL) no longer leaves a run that exits 0 with no
// summary: exit 3, a line naming the policy and the fold, its .error file written, the lock
// removed, and --resume finishes the run.
TEST_F(HostileRun, APluginThatEndsTheProcessIsNamedAndTheRunResumes) {
  for (const std::string how : {"exit", "abort", "segv", "_exit", "sigkill"}) {
    const std::string name = "ends_" + how;
    const std::string policies =
        " --set 'policies=[{label: Random, type: random}, {label: Ender, path: " +
        std::string(FIXTURE_ENDS_PROCESS) + "}]' --threads 1";
    const auto ended = curio::testing::run_command(
        "CURIO_FIXTURE_END=" + how + " " + std::string(CURIO_TEST_BIN_DIR) + "/curio-run " +
            tiny() + out(name) + policies,
        root_ / ".io");
    const fs::path dir = root_ / name / "tiny";
#if defined(__SANITIZE_ADDRESS__)
    if (how == "abort" || how == "segv") continue;  // the sanitizer's own handlers report a crash
#endif
    EXPECT_EQ(ended.exit_code, 3) << how << ": " << ended.all();
    EXPECT_NE(ended.all().find("Ender on tiny fold"), std::string::npos) << ended.all();
    const std::map<std::string, std::string> cause = {
        {"exit", "called exit()"},
        {"abort", "SIGABRT"},
        {"segv", "SIGSEGV"},
        {"_exit", "it ended the process with _exit(0)"},
        {"sigkill",
         "the process was killed (SIGKILL: by another process, or by the kernel when memory ran "
         "out)"}};
    EXPECT_NE(ended.all().find(cause.at(how)), std::string::npos) << ended.all();
    EXPECT_FALSE(fs::exists(dir / ".curio.lock")) << how;
    bool error_file = false;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      error_file = error_file || e.path().extension() == ".error";
    EXPECT_TRUE(error_file) << how << ": no .error file";
    const auto resumed = run(out(name) + policies + " --resume");
    EXPECT_EQ(resumed.code, 0) << how << ": " << resumed.out;
    EXPECT_TRUE(fs::exists(dir / "summary.json")) << how;
  }
}

// A plug-in's own bad default is the plug-in's fault: the message names it, not a line of
// the experiment file that never set the key.
TEST_F(HostileRun, APluginsBadDefaultNamesThePlugin) {
  const auto r = run(out("bad_default") + " --set 'policies=[{label: B, path: " +
                     std::string(FIXTURE_BAD_DEFAULT) + "}]'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("fixture_bad_default"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("declares the default 'many' for its integer param 'level'"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("tiny.yaml:"), std::string::npos) << r.out;
}
