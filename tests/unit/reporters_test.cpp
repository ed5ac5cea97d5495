// SPDX-License-Identifier: MIT
// A reporter added to a run and a callback added to a training: each is called with the
// run's or the training's data, and the built-in files are the bytes of a run without it.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/run/evaluation.hpp>
#include <curio/engine/run/reporter.hpp>
#include <curio/engine/training/trainer.hpp>
#include <curio/engine/training/training_callback.hpp>
#include <curio/errors.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;

fs::path root() {
  static const fs::path r =
      fs::temp_directory_path() / ("curio_reporters_test_" + std::to_string(::getpid()));
  return r;
}

class ReportersTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::create_directories(root());
    ::setenv("CURIO_CACHE_DIR", (root() / "cache").c_str(), 1);
    // No source tree to check: the training's sidecar records none.
    ::setenv("CURIO_SOURCE_TREE", "", 1);
  }
  static void TearDownTestSuite() { fs::remove_all(root()); }

  static curio::Experiment tiny_run(const std::string& out) {
    return curio::load_experiment(
        std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/tiny.yaml",
        {"datasets.tiny.path=" + (root() / "data").string(),
         "output_dir=" + (root() / out).string()});
  }
  static curio::Experiment tiny_training(const std::string& out) {
    const fs::path dir = root() / out;
    return curio::load_experiment(
        std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/learned_tiny.yaml",
        {"datasets.tiny_train.path=" + (root() / "train").string(),
         "datasets.tiny_val.path=" + (root() / "val").string(), "output_dir=" + dir.string(),
         "train.checkpoint=" + (dir / "tiny.ckpt").string(), "train.episodes=4",
         "train.images_per_episode=5", "train.validate_every=2",
         "train.validation_images_per_fold=5", "protocol.rounds=5", "protocol.recall_at=[5]"});
  }
  static curio::TrainOptions train_options() {
    curio::TrainOptions o;
    o.progress = false;
    o.allow_dirty = true;
    o.threads = 2;  // the validation runs beside the episodes
    return o;
  }
  /// The training without added callbacks, in <root>/tplain (ctest runs each test alone).
  static curio::TrainSummary plain_training() {
    static const curio::TrainSummary summary =
        curio::train_policy(tiny_training("tplain"), train_options());
    return summary;
  }
};

/// Every file under `dir`, by its path relative to it.
std::map<std::string, std::string> files_under(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file())
      files[fs::relative(entry.path(), dir).string()] = read_text(entry.path());
  return files;
}

/// Records what a run tells its reporters, checking on the way what is on disk.
class RecordingReporter : public curio::RunReporter {
 public:
  void on_run_start(const curio::RunStart& s) override {
    ++starts;
    start_dir = s.results_dir;
    run_json_written = fs::exists(s.results_dir / "run.json");
    computation_hash = s.run_record.value("computation_hash", "");
  }
  void on_unit_played(const curio::RunUnit& u, const curio::EpisodeLog& log,
                      const curio::AttributeSchema&) override {
    std::lock_guard<std::mutex> guard(mutex);
    played.insert(u.policy_label + "/" + std::to_string(u.fold));
    images[u.policy_label + "/" + std::to_string(u.fold)] = static_cast<int>(log.images.size());
    // The fold files come first: they are whole before any later reporter hears of the unit.
    if (!fs::exists(u.csv())) csv_missing_when_played = true;
  }
  void on_unit_done(const curio::UnitDone& d) override {
    std::lock_guard<std::mutex> guard(mutex);  // the runner serialises; this checks it does
    finished.push_back(d.finished);
    totals.insert(d.total);
    if (d.error.empty()) {
      recalls.push_back(d.recall);
      rounds = d.rounds;
      EXPECT_NE(std::find(d.files.begin(), d.files.end(), d.unit.csv()), d.files.end());
      EXPECT_NE(std::find(d.files.begin(), d.files.end(), d.unit.recognition()), d.files.end());
      EXPECT_NE(std::find(d.files.begin(), d.files.end(), d.unit.bound()), d.files.end());
    } else {
      errors[d.unit.policy_label + "/" + std::to_string(d.unit.fold)] = d.error;
    }
  }
  void on_run_end(const curio::RunEnd& e) override {
    ++ends;
    end_units = e.units;
    end_failed = e.failed;
    summary_units = e.summary ? e.summary->units : -1;
    // The built-in reporters come first: summary, manifest and tables are on disk.
    for (const char* f : {"summary.json", "manifest.json", "table.md"})
      if (fs::exists(e.results_dir / f)) on_disk_at_end.insert(f);
    shard = e.shard;
  }

  std::mutex mutex;
  int starts = 0, ends = 0, rounds = 0, end_units = -1, end_failed = -1, summary_units = -1;
  fs::path start_dir;
  bool run_json_written = false, csv_missing_when_played = false;
  std::string computation_hash, shard;
  std::set<std::string> played, on_disk_at_end;
  std::map<std::string, int> images;
  std::map<std::string, std::string> errors;
  std::vector<int> finished;
  std::set<int> totals;
  std::vector<double> recalls;
};

TEST_F(ReportersTest, AnAddedReporterHearsEveryUnitAndLeavesTheBuiltInFilesAsTheyWere) {
  curio::RunOptions plain;
  plain.progress = false;
  plain.threads = 2;
  ASSERT_EQ(curio::run_experiment(tiny_run("plain"), plain), 0);

  auto recorder = std::make_shared<RecordingReporter>();
  curio::RunOptions watched = plain;
  watched.extra_reporters = {recorder};
  ASSERT_EQ(curio::run_experiment(tiny_run("watched"), watched), 0);

  const fs::path out = root() / "watched" / "tiny";
  EXPECT_EQ(recorder->starts, 1);
  EXPECT_EQ(recorder->start_dir, out);
  EXPECT_TRUE(recorder->run_json_written);
  EXPECT_FALSE(recorder->computation_hash.empty());
  EXPECT_EQ(recorder->computation_hash,
            nlohmann::json::parse(read_text(out / "run.json"))["computation_hash"]);
  EXPECT_EQ(recorder->played, (std::set<std::string>{"Random/0", "Random/1", "Entropy+Context/0",
                                                     "Entropy+Context/1"}));
  for (const auto& [unit, n] : recorder->images) EXPECT_EQ(n, 3) << unit;
  EXPECT_FALSE(recorder->csv_missing_when_played);
  EXPECT_EQ(recorder->finished, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(recorder->totals, (std::set<int>{4}));
  EXPECT_EQ(recorder->rounds, 5);
  for (double r : recorder->recalls) EXPECT_TRUE(r >= 0.0 && r <= 1.0) << r;
  EXPECT_TRUE(recorder->errors.empty());
  EXPECT_EQ(recorder->ends, 1);
  EXPECT_EQ(recorder->end_units, 4);
  EXPECT_EQ(recorder->end_failed, 0);
  EXPECT_EQ(recorder->summary_units, 4);
  EXPECT_TRUE(recorder->shard.empty());
  EXPECT_EQ(recorder->on_disk_at_end,
            (std::set<std::string>{"summary.json", "manifest.json", "table.md"}));

  // With it installed, every file but the two that name times, paths and code is the same.
  auto before = files_under(root() / "plain" / "tiny");
  auto after = files_under(out);
  for (auto* files : {&before, &after}) files->erase("manifest.json"), files->erase("run.json");
  ASSERT_GT(before.size(), 10u);
  EXPECT_EQ(before.size(), after.size());
  for (const auto& [name, bytes] : before) {
    ASSERT_TRUE(after.count(name)) << name;
    EXPECT_TRUE(after.at(name) == bytes) << name << " differs";
  }
}

/// Fails one unit after the fold files are written.
class FailingReporter : public curio::RunReporter {
 public:
  void on_unit_played(const curio::RunUnit& u, const curio::EpisodeLog&,
                      const curio::AttributeSchema&) override {
    if (u.policy_label == "Random" && u.fold == 1)
      throw std::runtime_error("the watcher refused it");
  }
};

TEST_F(ReportersTest, AReporterThatThrowsOnAUnitFailsThatUnitOnly) {
  auto recorder = std::make_shared<RecordingReporter>();
  curio::RunOptions options;
  options.progress = false;
  options.extra_reporters = {std::make_shared<FailingReporter>(), recorder};
  EXPECT_EQ(curio::run_experiment(tiny_run("failing"), options), 1);
  const fs::path unit = root() / "failing" / "tiny" / "random" / "tiny";
  // A failed unit has no fold CSV, so the summary counts it failed and a resume runs it.
  EXPECT_FALSE(fs::exists(unit / "fold_01.csv"));
  EXPECT_EQ(read_text(unit / "fold_01.error"), "the watcher refused it\n");
  EXPECT_TRUE(fs::exists(unit / "fold_00.csv"));
  EXPECT_EQ(recorder->errors,
            (std::map<std::string, std::string>{{"Random/1", "the watcher refused it"}}));
  EXPECT_EQ(recorder->end_failed, 1);
  EXPECT_TRUE(fs::exists(root() / "failing" / "tiny" / "summary.json"));
}

/// Fails the run once its units are done.
class ThrowingAtUnitDone : public curio::RunReporter {
 public:
  void on_unit_done(const curio::UnitDone&) override { throw std::runtime_error("watcher down"); }
};

TEST_F(ReportersTest, AReporterThatThrowsOnUnitDoneFailsTheRunAfterEveryUnit) {
  curio::RunOptions options;
  options.progress = false;
  options.extra_reporters = {std::make_shared<ThrowingAtUnitDone>()};
  try {
    curio::run_experiment(tiny_run("down"), options);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "watcher down");
  }
  const fs::path out = root() / "down" / "tiny";
  for (const char* f : {"random/tiny/fold_00.csv", "random/tiny/fold_01.csv",
                        "entropy_context/tiny/fold_00.csv", "entropy_context/tiny/fold_01.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

/// Records what a training tells its callbacks, in order, checking on the way what is on disk.
class RecordingCallback : public curio::TrainingCallback {
 public:
  explicit RecordingCallback(fs::path dir) : dir_(std::move(dir)) {}
  void on_training_start(const curio::TrainingStart& s) override {
    events.push_back("start " + std::to_string(s.episodes_done) + "/" + std::to_string(s.episodes));
    EXPECT_EQ(s.training_dir, dir_ / (s.experiment.name + "_training"));
  }
  void on_update_done(const curio::UpdateDone& u) override {
    std::string e = "update";
    for (const auto& p : u.played) {
      e += " " + std::to_string(p.episode);
      EXPECT_TRUE(p.recall >= 0.0 && p.recall <= 1.0);
      EXPECT_FALSE(p.stats.empty());
    }
    events.push_back(e + " -> " + std::to_string(u.episodes_done));
    EXPECT_FALSE(u.policy_state.empty());
  }
  void on_validation(const curio::ValidationDone& v) override {
    events.push_back("validation " + std::to_string(v.episode) + (v.best ? " best" : ""));
    EXPECT_TRUE(v.recall >= 0.0 && v.recall <= 1.0);
    EXPECT_TRUE(v.auc >= 0.0 && v.auc <= 1.0);
    if (v.best) best_state = v.policy_state;
  }
  void on_state_saved(const curio::StateSaved& s) override {
    events.push_back("saved " + std::to_string(s.episodes_done));
    EXPECT_TRUE(fs::exists(s.path));
    // The curves were written with the state: a header and a row per episode.
    const std::string csv = read_text(s.path.parent_path() / "training_curves.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), s.episodes_done + 1);
  }
  void on_checkpoint(const curio::CheckpointWritten& c) override {
    events.push_back("checkpoint " + std::to_string(c.episode));
    checkpoint_path = c.path;
    checkpoint_recall = c.validation_recall;
    EXPECT_TRUE(fs::exists(c.path + ".json"));
  }
  void on_training_end(const curio::TrainingEnd& e) override {
    events.push_back(std::string("end ") + std::to_string(e.episodes_done) +
                     (e.finished ? " finished" : " stopped"));
  }

  std::vector<std::string> events;
  std::string best_state, checkpoint_path;
  double checkpoint_recall = -2.0;

 private:
  fs::path dir_;
};

TEST_F(ReportersTest, AnAddedCallbackHearsTheTrainingAndLeavesItsFilesAsTheyWere) {
  const curio::TrainSummary plain = plain_training();
  ASSERT_EQ(plain.episodes_done, 4);

  auto recorder = std::make_shared<RecordingCallback>(root() / "twatched");
  curio::TrainOptions options = train_options();
  options.extra_callbacks = {recorder};
  const curio::TrainSummary watched = curio::train_policy(tiny_training("twatched"), options);

  // An added callback hears each hook after the built-in ones, and the events those raise
  // (a validation, a saved state, the checkpoint) while they handle it. Episode 2's
  // validation runs beside episodes 3 and 4 and lands in update 4; episode 4's after it.
  const std::string fourth = watched.best_episode == 4 ? " best" : "";
  EXPECT_EQ(
      recorder->events,
      (std::vector<std::string>{
          "start 0/4", "saved 1", "update 1 -> 1", "saved 2", "update 2 -> 2", "saved 3",
          "update 3 -> 3", "validation 2 best", "saved 4", "update 4 -> 4", "validation 4" + fourth,
          "saved 4", "checkpoint " + std::to_string(watched.best_episode), "end 4 finished"}));
  const fs::path ckpt = root() / "twatched" / "tiny.ckpt";
  EXPECT_EQ(recorder->checkpoint_path, ckpt.string());
  EXPECT_EQ(recorder->checkpoint_recall, watched.best_validation);
  EXPECT_EQ(recorder->best_state, read_text(ckpt));

  // The training's files are the bytes of one without the callback.
  EXPECT_EQ(watched.best_episode, plain.best_episode);
  EXPECT_TRUE(read_text(ckpt) == read_text(root() / "tplain" / "tiny.ckpt"));
  for (const char* f : {"training_curves.csv", "train_state.bin", "training_curves.svg"})
    EXPECT_TRUE(read_text(root() / "twatched" / "learned_tiny_training" / f) ==
                read_text(root() / "tplain" / "learned_tiny_training" / f))
        << f;
}

TEST_F(ReportersTest, AResumedTrainingTellsItsCallbacksWhereItStarts) {
  plain_training();
  curio::TrainOptions first = train_options();
  first.stop_after = 3;
  auto stopped = std::make_shared<RecordingCallback>(root() / "tresume");
  first.extra_callbacks = {stopped};
  curio::train_policy(tiny_training("tresume"), first);
  // Stopped as if killed: episode 2's validation was still running, so it is in the state.
  EXPECT_EQ(stopped->events.back(), "end 3 stopped");
  EXPECT_EQ(std::count(stopped->events.begin(), stopped->events.end(), "validation 2 best"), 0);

  curio::TrainOptions second = train_options();
  second.resume = true;
  auto resumed = std::make_shared<RecordingCallback>(root() / "tresume");
  second.extra_callbacks = {resumed};
  curio::train_policy(tiny_training("tresume"), second);
  ASSERT_GE(resumed->events.size(), 4u);
  EXPECT_EQ(resumed->events[0], "start 3/4");
  EXPECT_EQ(resumed->events[1], "validation 2 best");  // run again, and done within update 4
  EXPECT_EQ(resumed->events.back(), "end 4 finished");
  EXPECT_TRUE(read_text(root() / "tresume" / "tiny.ckpt") ==
              read_text(root() / "tplain" / "tiny.ckpt"));
}

}  // namespace
