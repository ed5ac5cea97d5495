// SPDX-License-Identifier: MIT
// Unit under test: experiment files (load_experiment, --set overrides, validate_params).
#include <curio/engine/config/config_fields.hpp>
#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/metric.hpp>
#include <curio/engine/host/plugin_params.hpp>
#include <curio/engine/results/manifest.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

namespace curio {
namespace {
namespace fs = std::filesystem;

class ExperimentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("curio_experiment_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string error_of(const std::string& file, const std::vector<std::string>& sets = {}) {
    try {
      load_experiment(file, sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }

  static constexpr const char* kValid =
      "schema_version: 1\n"
      "experiment: tiny\n"
      "seed: 7\n"
      "datasets:\n"
      "  toy: {path: data/toy}\n"
      "  std_test: {generate: {split: standard, subset: test, count: 20}}\n"
      "evaluate: [toy]\n"
      "protocol: {folds: 2, images_per_fold: 3, rounds: 5, recall_at: [1, 5]}\n"
      "vision: {type: blind}\n"
      "policies:\n"
      "  - {label: Random, type: random, params: {one_hop: false}}\n"
      "  - {path: ../lib/libmine.so}\n";
  fs::path dir_;
};

TEST_F(ExperimentTest, ReadsAValidFileWithDefaults) {
  const Experiment e = load_experiment(write("e.yaml", kValid), {});
  EXPECT_EQ(e.name, "tiny");
  EXPECT_EQ(e.seed, 7u);
  ASSERT_EQ(e.datasets.size(), 2u);
  EXPECT_EQ(e.datasets[0].name, "toy");
  EXPECT_EQ(e.datasets[0].path, (dir_ / "data/toy").string());
  EXPECT_TRUE(e.datasets[1].has_generate);
  EXPECT_EQ(e.datasets[1].generate.count, 20);
  EXPECT_EQ(e.datasets[1].generate.width, 480);
  EXPECT_EQ(e.protocol.folds, 2);
  EXPECT_EQ(e.protocol.recall_at, (std::vector<int>{1, 5}));
  EXPECT_DOUBLE_EQ(e.protocol.threshold_floor, 0.9);
  EXPECT_EQ(e.vision_training.steps, 50);
  EXPECT_DOUBLE_EQ(e.vision_training.learning_rate, 1e-4);
  EXPECT_EQ(e.oracle.type, "clevr");
  ASSERT_EQ(e.policies.size(), 2u);
  EXPECT_EQ(e.policies[0].label, "Random");
  EXPECT_EQ(e.policies[1].label, "libmine");
  EXPECT_EQ(e.policies[1].path,
            (dir_.parent_path() / "lib/libmine.so").lexically_normal().string());
}

TEST_F(ExperimentTest, UnknownKeyIsLocatedAndListsKnownKeys) {
  std::string text = kValid;
  text.replace(text.find("folds: 2"), 8, "fold: 2");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(
      error_of(f),
      f + ":8:12: unknown key 'fold' in 'protocol'; did you mean 'folds'? (known keys: folds, "
          "images_per_fold, rounds, recall_at, dialog_end, stop_when_all_known, "
          "threshold_floor, describe_asked_concept, recognition_every, fit_to_data)");
}

TEST_F(ExperimentTest, UnknownTopLevelKey) {
  const std::string f = write("e.yaml", std::string(kValid) + "polices: []\n");
  EXPECT_EQ(
      error_of(f),
      f + ":13:1: unknown key 'polices' in the document; did you mean 'policies'? (known keys: "
          "schema_version, experiment, extends, seed, seeds, threads, output_dir, "
          "datasets, evaluate, protocol, vision_training, vision_pretraining, vision, "
          "oracle, policies, policy_training, sweep, outputs)");
}

TEST_F(ExperimentTest, MissingKey) {
  std::string text = kValid;
  text.replace(text.find("vision: {type: blind}\n"), 22, "");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(error_of(f), f + ":1:1: missing key 'vision' in the document");
}

TEST_F(ExperimentTest, WrongType) {
  std::string text = kValid;
  text.replace(text.find("rounds: 5"), 9, "rounds: five");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(error_of(f), f + ":8:50: protocol.rounds: expected an integer, got 'five'");
}

// A value beyond an int is refused in its own type, never narrowed: 4294967301 is 2^32 + 5.
TEST_F(ExperimentTest, IntegersBeyondTheirTypeAreRefusedNotNarrowed) {
  std::string text = kValid;
  text.replace(text.find("recall_at: [1, 5]"), 17, "recall_at: [1, 4294967301]");
  const std::string f = write("e.yaml", text);
  EXPECT_NE(error_of(f).find("each K must lie in 0..rounds (5), got 4294967301"), std::string::npos)
      << error_of(f);
  text = kValid;
  text.replace(text.find("folds: 2"), 8, "folds: 4294967298");
  const std::string g = write("g.yaml", text);
  EXPECT_NE(error_of(g).find("protocol.folds"), std::string::npos) << error_of(g);
  EXPECT_NE(error_of(g).find("4294967298"), std::string::npos) << error_of(g);
}

TEST_F(ExperimentTest, SlotNeedsExactlyOneOfTypeAndPath) {
  std::string text = kValid;
  text.replace(text.find("{type: blind}"), 13, "{type: blind, path: x.so}");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(error_of(f), f + ":9:9: 'vision': give exactly one of 'type' (a plug-in name) or "
                             "'path' (a .so file)");
}

TEST_F(ExperimentTest, EvaluateNamesADeclaredDataset) {
  std::string text = kValid;
  text.replace(text.find("evaluate: [toy]"), 15, "evaluate: [toy, novel]");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(error_of(f), f + ":7:17: evaluate: no dataset named 'novel'; declared: toy, std_test");
}

TEST_F(ExperimentTest, BadYamlSyntaxIsLocated) {
  const std::string f = write("e.yaml", "schema_version: 1\nexperiment: [unclosed\n");
  const std::string msg = error_of(f);
  EXPECT_EQ(msg.rfind(f + ":3:", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid YAML"), std::string::npos) << msg;
}

// yaml-cpp 0.7's LoadAll() never returned on these (the fuzzer's timeout on a stray ','):
// each must be a located error, at once, and a real second document is still told apart.
TEST_F(ExperimentTest, StrayPunctuationIsLocatedNotALoop) {
  const std::pair<std::string, std::string> cases[] = {
      {",xtends: table1.yaml\nexperiment: child\n", ":1:1: invalid YAML: unexpected ','"},
      {"experiment: x\n,\n", ":2:1: invalid YAML"},
      {"]\n", ":1:1: invalid YAML"},
      {"schema_version: 1\n}\n", "invalid YAML"},
  };
  for (const auto& [text, needle] : cases) {
    const std::string f = write("e.yaml", text);
    const std::string msg = error_of(f);
    EXPECT_EQ(msg.rfind(f + ":", 0), 0u) << text << ": " << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << text << ": " << msg;
  }
  const std::string two = write("two.yaml", "schema_version: 1\n---\nseed: 6\n");
  EXPECT_NE(error_of(two).find(two + ":2:1: a second YAML document"), std::string::npos)
      << error_of(two);
}

TEST_F(ExperimentTest, MissingFile) {
  EXPECT_EQ(error_of((dir_ / "nope.yaml").string()),
            (dir_ / "nope.yaml").string() + ": cannot open file");
}

TEST_F(ExperimentTest, SetOverridesAnyKey) {
  const std::string f = write("e.yaml", kValid);
  const Experiment e = load_experiment(
      f, {"protocol.folds=4", "datasets.std_test.path=/data/mine", "policies.0.params.one_hop=true",
          "protocol.recall_at=[2, 3]", "seed=11"});
  EXPECT_EQ(e.protocol.folds, 4);
  EXPECT_EQ(e.dataset("std_test").path, "/data/mine");
  EXPECT_TRUE(e.dataset("std_test").has_generate);
  EXPECT_EQ(e.protocol.recall_at, (std::vector<int>{2, 3}));
  EXPECT_EQ(e.seed, 11u);
  EXPECT_EQ(e.policies[0].params["one_hop"].Scalar(), "true");
  EXPECT_EQ(e.resolved["protocol"]["folds"].Scalar(), "4");
}

TEST_F(ExperimentTest, BadSetValuesNameTheOption) {
  const std::string f = write("e.yaml", kValid);
  EXPECT_EQ(error_of(f, {"protocol.folds=many"}),
            "--set protocol.folds=many: expected an integer, got 'many'");
  EXPECT_EQ(error_of(f, {"protocol"}),
            "--set protocol: expected key=value (e.g. protocol.folds=2)");
  EXPECT_EQ(error_of(f, {"policies.5.type=x"}),
            "--set policies.5.type=x: '5' is not an index of 'policies' (it has 2 items)");
  const std::string msg = error_of(f, {"protocol.foldz=3"});
  EXPECT_EQ(msg.rfind("--set protocol.foldz=3: unknown key 'foldz' in 'protocol'; did you mean "
                      "'folds'? (known keys: folds",
                      0),
            0u)
      << msg;
}

TEST_F(ExperimentTest, ExtendsReplacesTopLevelKeys) {
  write("base.yaml", kValid);
  const std::string f = write("child.yaml",
                              "extends: base.yaml\nexperiment: child\n"
                              "protocol: {rounds: 60}\n");
  const Experiment e = load_experiment(f, {});
  EXPECT_EQ(e.name, "child");
  EXPECT_EQ(e.protocol.rounds, 60);
  EXPECT_EQ(e.protocol.folds, 12);  // the whole protocol section was replaced
  EXPECT_EQ(e.seed, 7u);
}

TEST_F(ExperimentTest, ExtendsIsOneLevelOnly) {
  write("a.yaml", "schema_version: 1\n");
  const std::string b = write("b.yaml", "extends: a.yaml\n");
  const std::string c = write("c.yaml", "extends: b.yaml\n");
  EXPECT_EQ(error_of(c), b + ":1:10: extends: a base file cannot extend another (one level only)");
}

TEST_F(ExperimentTest, APathTooLongForTheFileSystemIsAnErrorAtItsKey) {
  // Found by fuzz_experiment: std::filesystem's throwing checks escaped as filesystem_error.
  const std::string name(300, 'x');
  const std::string child = write("child.yaml", "extends: " + name + ".yaml\n");
  const std::string extends_error = error_of(child);
  EXPECT_NE(extends_error.find(child + ":1:10: extends: cannot read '"), std::string::npos)
      << extends_error;
  EXPECT_NE(extends_error.find("File name too long"), std::string::npos) << extends_error;
  const std::string ref =
      write("ref.yaml", std::string(kValid) + "outputs:\n  reference: " + name + ".yaml\n");
  const std::string reference_error = error_of(ref);
  EXPECT_NE(reference_error.find("cannot read '"), std::string::npos) << reference_error;
  EXPECT_NE(reference_error.find("File name too long"), std::string::npos) << reference_error;
}

// Issue 29: a flow value given with --set has marks that are columns of the option, not
// lines of the file: an error about it names the option ("exp.yaml:1:56" misled).
TEST_F(ExperimentTest, AnErrorInASetValueNamesTheSetNotTheFile) {
  const std::string f = write("e.yaml", kValid);
  const std::string option = "protocol={folds: two, images_per_fold: 3}";
  const std::string e = error_of(f, {option});
  EXPECT_EQ(e.rfind("--set " + option + ": ", 0), 0u) << e;
  EXPECT_EQ(e.find(f), std::string::npos) << e;
}

TEST_F(ExperimentTest, DatasetNeedsPathOrGenerate) {
  std::string text = kValid;
  text.replace(text.find("{path: data/toy}"), 16, "{schema: standard}");
  const std::string f = write("e.yaml", text);
  EXPECT_EQ(error_of(f), f + ":5:8: 'datasets.toy': give a 'path', or 'generate' to render it "
                             "(e.g. --set datasets.toy.path=DIR)");
}

TEST_F(ExperimentTest, ValidationFallsBetweenTrainingBatches) {
  const std::string f = write("e.yaml", std::string(kValid) +
                                            "train: {dataset: toy, checkpoint: p.ckpt, "
                                            "batch_episodes: 4, validate_every: 6}\n");
  EXPECT_EQ(error_of(f), f + ":13:78: train.validate_every: must be a multiple of "
                             "train.batch_episodes (4)");
  const Experiment e = load_experiment(f, {"train.validate_every=8"});
  EXPECT_EQ(e.policy_training.batch_episodes, 4);
  EXPECT_EQ(load_experiment(f, {"train.batch_episodes=1", "train.validate_every=6"})
                .policy_training.batch_episodes,
            1);
}

TEST_F(ExperimentTest, SweepsAreCheckedBeforeAnythingRuns) {
  std::string text = kValid;
  text.replace(text.find("evaluate: [toy]"), 15, "evaluate: [std_test]");
  text.replace(text.find("subset: test"), 12, "subset: val");
  const std::string f = write("e.yaml", text + "sweep: {key: protocol.rounds, values: [5, 10]}\n");
  const Experiment e = load_experiment(f, {});
  EXPECT_TRUE(e.sweep.present);
  EXPECT_EQ(e.sweep.values, (std::vector<std::string>{"5", "10"}));
  EXPECT_EQ(e.sweep.metric, "R@5");
  auto error_with = [&](const std::string& sweep) {
    return error_of(write("s.yaml", text + "sweep: " + sweep + "\n"));
  };
  EXPECT_NE(error_with("{key: experiment, values: [a]}").find("is set by the sweep itself"),
            std::string::npos);
  EXPECT_NE(error_with("{key: seed, values: [1, 1]}").find("'1' is listed twice"),
            std::string::npos);
  EXPECT_NE(error_with("{key: seed, values: []}").find("at least one value"), std::string::npos);
  EXPECT_NE(error_with("{key: seed, values: [1], metric: R@7}").find("expected AUC or R@K"),
            std::string::npos);
  EXPECT_NE(error_with("{key: seed, values: [1], mertic: AUC}").find("mertic"), std::string::npos);
  // A test split, or data read from a path, cannot be where a default is chosen.
  EXPECT_NE(error_of(write("t.yaml", std::string(kValid) + "sweep: {key: seed, values: [1]}\n"))
                .find("evaluated dataset 'toy' is read from a path, not generated"),
            std::string::npos);
}

// What load_experiment logs while `body` runs.
template <class F>
std::string warnings_of(F&& body) {
  std::ostringstream out;
  auto logger = std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(out));
  logger->set_pattern("%v");
  const auto before = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  body();
  spdlog::set_default_logger(before);
  return out.str();
}

constexpr const char* kOldSections =
    "training: {steps: 7}\n"
    "pretrain: {dataset: toy, steps: 9}\n"
    "train: {dataset: toy, checkpoint: p.ckpt, episodes: 3}\n";
constexpr const char* kNewSections =
    "vision_training: {steps: 7}\n"
    "vision_pretraining: {dataset: toy, steps: 9}\n"
    "policy_training: {dataset: toy, checkpoint: p.ckpt, episodes: 3}\n";

TEST_F(ExperimentTest, OldSectionNamesAreReadWithOneWarningPerFile) {
  const std::string f = write("old.yaml", std::string(kValid) + kOldSections);
  Experiment e;
  const std::string log = warnings_of([&] { e = load_experiment(f, {}); });
  EXPECT_EQ(e.vision_training.steps, 7);
  EXPECT_EQ(e.vision_pretraining.steps, 9);
  EXPECT_TRUE(e.vision_pretraining.present);
  EXPECT_EQ(e.policy_training.episodes, 3);
  EXPECT_EQ(e.policy_training.checkpoint, (dir_ / "p.ckpt").string());
  EXPECT_EQ(
      log,
      f +
          ":13:1: 'training:' is the old name of 'vision_training:'; it is read as that, rename "
          "it\n" +
          f +
          ":14:1: 'pretrain:' is the old name of 'vision_pretraining:'; it is read as that, rename "
          "it\n" +
          f +
          ":15:1: 'train:' is the old name of 'policy_training:'; it is read as that, rename it\n");
  // Once per file: a sweep reads its file again for every value.
  EXPECT_EQ(warnings_of([&] { load_experiment(f, {}); }), "");
  // The manifest records the new names.
  EXPECT_TRUE(e.resolved["policy_training"].IsDefined());
  EXPECT_FALSE(e.resolved["train"].IsDefined());
  // Errors name the key as the file writes it.
  const std::string bad = write("bad.yaml", std::string(kValid) + "training: {steps: 0}\n");
  warnings_of(
      [&] { EXPECT_EQ(error_of(bad), bad + ":13:19: training.steps: must be positive, got 0"); });
}

TEST_F(ExperimentTest, OldAndNewNamesGiveOneComputation) {
  const std::string old_file = write("old.yaml", std::string(kValid) + kOldSections);
  const std::string new_file = write("new.yaml", std::string(kValid) + kNewSections);
  Experiment old_e, new_e;
  warnings_of([&] { old_e = load_experiment(old_file, {}); });
  const std::string log = warnings_of([&] { new_e = load_experiment(new_file, {}); });
  EXPECT_EQ(log, "");
  EXPECT_EQ(new_e.vision_training.steps, 7);
  EXPECT_EQ(new_e.vision_pretraining.dataset, "toy");
  EXPECT_EQ(new_e.policy_training.checkpoint, old_e.policy_training.checkpoint);
  EXPECT_EQ(computation_hash(new_e), computation_hash(old_e));
  EXPECT_EQ(resolved_config(new_e).dump(), resolved_config(old_e).dump());
  // Later messages (curio-train's) name a section's keys as each file spells them.
  EXPECT_EQ(old_e.section_key("policy_training"), "train");
  EXPECT_EQ(old_e.section_key("vision_training"), "training");
  EXPECT_EQ(new_e.section_key("policy_training"), "policy_training");
  EXPECT_EQ(new_e.section_key("vision_pretraining"), "vision_pretraining");
}

TEST_F(ExperimentTest, BothNamesOfOneSectionAreALocatedError) {
  const std::string f =
      write("e.yaml", std::string(kValid) + "train: {dataset: toy, checkpoint: a}\n" +
                          "policy_training: {dataset: toy, checkpoint: b}\n");
  EXPECT_EQ(error_of(f), f + ":13:1: 'train' and 'policy_training' are the old and the new name "
                             "of one section; keep only 'policy_training'");
}

TEST_F(ExperimentTest, SetTakesEitherNameOfASection) {
  const std::string new_file = write("new.yaml", std::string(kValid) + kNewSections);
  const Experiment a = load_experiment(new_file, {"train.episodes=5", "training.steps=11"});
  EXPECT_EQ(a.policy_training.episodes, 5);
  EXPECT_EQ(a.vision_training.steps, 11);
  EXPECT_FALSE(a.resolved["train"].IsDefined());
  const Experiment b = load_experiment(new_file, {"policy_training.episodes=6"});
  EXPECT_EQ(b.policy_training.episodes, 6);
  // A section the file does not have yet, under either name.
  const std::string plain = write("plain.yaml", kValid);
  EXPECT_EQ(load_experiment(plain, {"vision_training.steps=4"}).vision_training.steps, 4);
  EXPECT_EQ(load_experiment(plain, {"training.steps=3"}).vision_training.steps, 3);
  EXPECT_EQ(error_of(new_file, {"train.episodez=3"})
                .rfind("--set train.episodez=3: unknown key "
                       "'episodez' in 'train'; did you mean "
                       "'episodes'?",
                       0),
            0u);
}

TEST_F(ExperimentTest, ExtendsReplacesASectionUnderEitherName) {
  write("base.yaml", std::string(kValid) + kOldSections);
  const std::string f = write("child.yaml",
                              "extends: base.yaml\n"
                              "policy_training: {dataset: toy, checkpoint: c.ckpt}\n");
  Experiment e;
  warnings_of([&] { e = load_experiment(f, {}); });
  EXPECT_EQ(e.policy_training.checkpoint, (dir_ / "c.ckpt").string());
  EXPECT_EQ(e.policy_training.episodes, 200);  // the whole section was replaced
  EXPECT_EQ(e.vision_training.steps, 7);
}

// The checkpoint curio-train writes and the one a policy slot reads are one path.
TEST_F(ExperimentTest, TrainedAndReadCheckpointsResolveAlike) {
  std::string text = kValid;
  text.replace(text.find("{one_hop: false}"), 16, "{checkpoint: ckpt/p.ckpt}");
  const Experiment e = load_experiment(
      write("e.yaml", text + "policy_training: {dataset: toy, checkpoint: ckpt/p.ckpt}\n"), {});
  // The host resolves a slot's path params (plugin_params.cpp) by resolve_experiment_path.
  EXPECT_EQ(resolve_experiment_path(e.base_dir, e.policies[0].params["checkpoint"].Scalar()),
            e.policy_training.checkpoint);
  EXPECT_EQ(e.policy_training.checkpoint, (dir_ / "ckpt/p.ckpt").string());
  EXPECT_EQ(resolve_experiment_path("/base", "/abs/x.ckpt"), "/abs/x.ckpt");
  EXPECT_EQ(resolve_experiment_path("/base/d", "../x.ckpt"), "/base/x.ckpt");
}

TEST(ExperimentKeysTest, DefaultsInTheKeysComeFromTheStructs) {
  auto default_of = [](const std::string& key) {
    for (const auto& k : experiment_keys())
      if (k.path == key) return k.default_value;
    return std::string("(no such key)");
  };
  EXPECT_EQ(default_of("vision_training.learning_rate"),
            default_text(VisionTraining{}.learning_rate));
  EXPECT_EQ(default_of("vision_training.learning_rate"), "0.0001");
  EXPECT_EQ(default_of("protocol.folds"), std::to_string(Protocol{}.folds));
  EXPECT_EQ(default_of("policy_training.episodes"), std::to_string(TrainingSpec{}.episodes));
  EXPECT_EQ(default_of("datasets.*.generate.seed"), "2018");
  EXPECT_EQ(default_of("training.steps"), "(no such key)");
}

TEST(ValidateParamsTest, FillsDefaultsAndChecksTypes) {
  const std::vector<ParamSpec> specs = {
      {"hidden", ParamType::integer, "64", false, "units"},
      {"rate", ParamType::number, "0.5", false, ""},
      {"checkpoint", ParamType::path, "", true, ""},
  };
  const YAML::Node ok = YAML::Load("{hidden: 32, checkpoint: w.bin}");
  const auto v = validate_params(specs, ok, "e.yaml", "policies[0].params", "/base");
  EXPECT_EQ(v.at("hidden").integer, 32);
  EXPECT_DOUBLE_EQ(v.at("rate").number, 0.5);
  EXPECT_EQ(v.at("rate").where, "default");
  EXPECT_EQ(v.at("checkpoint").text, "/base/w.bin");
  EXPECT_EQ(v.at("hidden").where, "e.yaml:1:10");

  try {
    validate_params(specs, YAML::Load("{hiden: 3, checkpoint: x}"), "e.yaml", "policies[0].params",
                    "/");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "e.yaml:1:2: unknown key 'hiden' in 'policies[0].params'; did you mean 'hidden'? "
                 "(known keys: "
                 "hidden, rate, checkpoint)");
  }
  try {
    validate_params(specs, YAML::Load("{hidden: 3}"), "e.yaml", "policies[0].params", "/");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "e.yaml:1:1: missing key 'checkpoint' in 'policies[0].params'");
  }
  try {
    validate_params(specs, YAML::Load("{hidden: 2.5, checkpoint: x}"), "e.yaml", "p", "/");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "e.yaml:1:10: p.hidden: expected an integer, got '2.5'");
  }
}

// Issue 28: one Metric type names every metric a run reports, and reads the names back.
TEST(MetricTest, NamesRoundTripAndOtherTextIsNoMetric) {
  const std::vector<std::pair<Metric, std::string>> named = {
      {Metric::recall_at(50), "R@50"},
      {Metric::auc(), "AUC"},
      {Metric::recognition(), "VR@final"},
      {Metric::recall_at(10).of_bound(false), "bound R@10"},
      {Metric::auc().of_bound(true), "blind bound AUC"},
      {Metric::recall_at(0).share(), "share R@0"}};
  for (const auto& [m, name] : named) {
    EXPECT_EQ(m.name(), name);
    ASSERT_TRUE(Metric::parse(name).has_value()) << name;
    EXPECT_TRUE(*Metric::parse(name) == m) << name;
  }
  EXPECT_TRUE(Metric::parse("AUC")->is_auc());
  EXPECT_FALSE(Metric::parse("R@5")->about_bound());
  EXPECT_TRUE(Metric::parse("share R@5")->about_bound());
  for (const char* other : {"", "R@", "R@x", "R@05", "R@99999999999", "r@5", "auc", "share AUC",
                            "bound VR@final", "bound  R@5", "R@5 "})
    EXPECT_FALSE(Metric::parse(other).has_value()) << other;
}

// Issue 28: the getters check the type the spec declared: a boolean read with get_int()
// was 0, silently; now it is an error naming the plug-in, the param and both types.
TEST(ValidateParamsTest, GettersCheckTheDeclaredType) {
  const std::vector<ParamSpec> specs = {{"flag", ParamType::boolean, "true", false, ""},
                                        {"count", ParamType::integer, "7", false, ""},
                                        {"rate", ParamType::number, "0.5", false, ""}};
  PluginConfig c;
  c.plugin_name = "p";
  c.values = validate_params(specs, YAML::Load("{}"), "e.yaml", "params", "/");
  EXPECT_TRUE(c.get_bool("flag"));
  EXPECT_EQ(c.get_int("count"), 7);
  EXPECT_DOUBLE_EQ(c.get_double("count"), 7.0);  // an integer reads as a number too
  EXPECT_DOUBLE_EQ(c.get_double("rate"), 0.5);
  EXPECT_EQ(c.get_string("rate"), "0.5");  // any value as written
  try {
    c.get_int("flag");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "plug-in 'p' read its boolean param 'flag' with get_int(), which reads "
                 "an integer; declare the param as an integer or read it with get_bool()");
  }
  EXPECT_THROW(c.get_bool("rate"), ConfigError);
  EXPECT_THROW(c.get_double("flag"), ConfigError);
}

// Issue 30: a quoted scalar is marked as such (ParamValue::quoted), and quoted scalars inside a
// list or mapping stay quoted in its flow text, so a plug-in that types values itself (the
// python policy) keeps "12" a string.
TEST(ValidateParamsTest, QuotedScalarsStayStringsInTheTextAnOpenSpecPasses) {
  const std::vector<ParamSpec> specs = {
      {"name", ParamType::string, "x", false, ""},
      {kAnyOtherParam, ParamType::string, "", false, "any other key"},
  };
  const auto v =
      validate_params(specs,
                      YAML::Load("{name: \"7\", n: \"12\", b: 'true', plain: 12, "
                                 "items: [\"12\", 12, 'a b', ~], m: {k: \"no\", j: no}}"),
                      "e.yaml", "policies[0].params", "/base");
  EXPECT_TRUE(v.at("name").quoted);
  EXPECT_EQ(v.at("name").text, "7");
  EXPECT_TRUE(v.at("n").quoted);
  EXPECT_EQ(v.at("n").text, "12");
  EXPECT_TRUE(v.at("b").quoted);
  EXPECT_FALSE(v.at("plain").quoted);
  EXPECT_EQ(v.at("items").text, "[\"12\", 12, \"a b\", ~]");
  EXPECT_EQ(v.at("m").text, "{k: \"no\", j: no}");
  EXPECT_FALSE(validate_params(specs, YAML::Load("{}"), "e.yaml", "p", "/").at("name").quoted);
}

// kAnyOtherParam: the declared keys are checked as ever, every other key passes as text.
TEST(ValidateParamsTest, AnOpenSpecPassesOtherKeysAsText) {
  const std::vector<ParamSpec> specs = {
      {"file", ParamType::path, "", true, ""},
      {kAnyOtherParam, ParamType::string, "", false, "any other key"},
  };
  const auto v =
      validate_params(specs, YAML::Load("{file: p.py, rate: 0.5, items: [1, 2], m: {a: 1}}"),
                      "e.yaml", "policies[0].params", "/base");
  EXPECT_EQ(v.count(kAnyOtherParam), 0u);
  EXPECT_EQ(v.at("file").text, "/base/p.py");
  EXPECT_EQ(v.at("rate").type, ParamType::string);
  EXPECT_EQ(v.at("rate").text, "0.5");
  EXPECT_EQ(v.at("rate").where, "e.yaml:1:20");
  EXPECT_EQ(v.at("items").text, "[1, 2]");
  EXPECT_EQ(v.at("m").text, "{a: 1}");
  EXPECT_FALSE(v.at("rate").quoted);
  EXPECT_FALSE(v.at("items").quoted);
  try {
    validate_params(specs, YAML::Load("{rate: 1}"), "e.yaml", "p", "/");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "e.yaml:1:1: missing key 'file' in 'p'");
  }
}

TEST(ExperimentKeysTest, KeysMarkdownIsCheckedIn) {
  std::ifstream in(std::string(CURIO_TEST_SOURCE_DIR) + "/experiments/KEYS.md");
  ASSERT_TRUE(in) << "experiments/KEYS.md is missing; run curio-run --print-keys";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), experiment_keys_markdown())
      << "experiments/KEYS.md is stale; regenerate it with curio-run --print-keys";
}

// The computation hash is what --resume and --merge compare: the shipped experiments hash as
// they did when it was recorded (the values below are theirs at 30d3def), whatever the code
// that computes it becomes.
TEST_F(ExperimentTest, TheShippedExperimentsKeepTheirComputationHashes) {
  const std::pair<const char*, const char*> pinned[] = {{"quick.yaml", "60c8da6beb0f1fec"},
                                                        {"table1.yaml", "db2b8a0f24f9244f"},
                                                        {"train_learned.yaml", "782ccd64889d132a"},
                                                        {"ours_partial.yaml", "89e33661d653aa91"}};
  for (const auto& [file, hash] : pinned)
    EXPECT_EQ(
        computation_hash(load_experiment(CURIO_SOURCE_DIR "/experiments/" + std::string(file), {})),
        hash)
        << file;
}

// Which keys change the computation is a flag on each field (FieldDoc::affects_results):
// the name, where results go, the thread count, the outputs and the checkpoint curio-train
// writes do not.
TEST_F(ExperimentTest, TheFieldsThatDoNotAffectResultsAreLeftOutOfTheHash) {
  std::vector<std::string> left_out;
  for (const ExperimentKey& k : experiment_keys())
    if (!k.affects_results) left_out.push_back(k.path);
  EXPECT_EQ(left_out, (std::vector<std::string>{
                          "experiment", "threads", "output_dir", "policy_training.checkpoint",
                          "outputs", "outputs.tables", "outputs.plots", "outputs.reference"}));
  const std::string file = CURIO_SOURCE_DIR "/experiments/train_learned.yaml";
  const std::string base = computation_hash(load_experiment(file, {}));
  for (const char* set : {"experiment=renamed", "threads=1", "output_dir=elsewhere",
                          "outputs.tables=false", "policy_training.checkpoint=other.ckpt"})
    EXPECT_EQ(computation_hash(load_experiment(file, {set})), base) << set;
  for (const char* set : {"protocol.folds=3", "vision_training.steps=7", "seed=5"})
    EXPECT_NE(computation_hash(load_experiment(file, {set})), base) << set;
}

// The manifest records the configuration typed, every key with the value the run used.
TEST_F(ExperimentTest, TheResolvedConfigurationIsTypedAndComplete) {
  const std::string f = write("typed.yaml", kValid);
  const nlohmann::ordered_json c = resolved_config(load_experiment(f, {"threads=3"}));
  EXPECT_EQ(c["schema_version"], 1);
  EXPECT_EQ(c["seed"], 7);
  EXPECT_EQ(c["threads"], 3);
  EXPECT_FALSE(c.contains("seeds")) << "one seed is written as seed alone";
  EXPECT_EQ(c["protocol"]["rounds"], 5);
  EXPECT_EQ(c["protocol"]["recall_at"], nlohmann::ordered_json({1, 5}));
  EXPECT_EQ(c["protocol"]["folds"], 2);
  // Keys the file leaves out are written with the defaults the run used.
  EXPECT_EQ(c["protocol"]["threshold_floor"], Protocol{}.threshold_floor);
  EXPECT_EQ(c["protocol"]["dialog_end"], "all_known");
  EXPECT_FALSE(c["protocol"].contains("stop_when_all_known")) << "an older spelling";
  EXPECT_EQ(c["vision_training"]["enabled"], true);
  EXPECT_EQ(c["vision_training"]["steps"], VisionTraining{}.steps);
  EXPECT_EQ(c["outputs"]["tables"], true);
  // Paths absolute; a section the file does not write (policy_training:) is not written.
  EXPECT_EQ(c["datasets"]["toy"]["path"], (dir_ / "data" / "toy").string());
  EXPECT_EQ(c["datasets"]["std_test"]["generate"]["count"], 20);
  EXPECT_EQ(c["datasets"]["std_test"]["generate"]["width"], GenerateSpec{}.width);
  EXPECT_FALSE(c.contains("policy_training"));
  EXPECT_FALSE(c.contains("vision_pretraining"));
  // A slot's params are the plug-in's to type: as written.
  EXPECT_EQ(c["policies"][0]["params"]["one_hop"], "false");
  EXPECT_EQ(c["policies"][1]["path"], (dir_.parent_path() / "lib" / "libmine.so").string());
  EXPECT_EQ(c["policies"][1]["label"], "libmine");
  EXPECT_EQ(c["oracle"], nlohmann::ordered_json({{"type", "clevr"}}));
}

// Every field writes itself back: the written configuration, read again as an experiment
// file (from another folder: its paths are absolute), gives the same configuration, for
// every shipped experiment. (A slot's params are as written: a relative path param there
// is the plug-in's to resolve, and the manifest's "plugins" records it resolved.)
TEST_F(ExperimentTest, TheResolvedConfigurationReadsBackToItself) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(CURIO_SOURCE_DIR "/experiments")) {
    if (entry.path().extension() != ".yaml" || entry.path().filename() == "paper_table1.yaml")
      continue;
    Experiment e;
    warnings_of([&] { e = load_experiment(entry.path().string(), {}); });
    const nlohmann::ordered_json c = resolved_config(e);
    YAML::Emitter out;
    out << config_yaml(c);
    const std::string again = write("again_" + entry.path().filename().string(), out.c_str());
    Experiment back;
    warnings_of([&] { back = load_experiment(again, {}); });
    EXPECT_EQ(resolved_config(back).dump(1), c.dump(1)) << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

// Older manifests hold every scalar as its text; newer ones typed: both read alike.
TEST_F(ExperimentTest, AManifestProtocolReadsTypedOrAsText) {
  const Protocol typed = read_protocol(
      config_yaml(
          nlohmann::ordered_json::parse(R"({"rounds": 7, "recall_at": [1, 7], "fit_to_data": true,
                                            "threshold_floor": 0.25})")),
      "m");
  const Protocol text = read_protocol(
      config_yaml(nlohmann::ordered_json::parse(R"({"rounds": "7", "recall_at": ["1", "7"],
                                            "fit_to_data": "true", "threshold_floor": "0.25"})")),
      "m");
  for (const Protocol& p : {typed, text}) {
    EXPECT_EQ(p.rounds, 7);
    EXPECT_EQ(p.recall_at, (std::vector<int>{1, 7}));
    EXPECT_TRUE(p.fit_to_data);
    EXPECT_EQ(p.threshold_floor, 0.25);
    EXPECT_EQ(p.folds, Protocol{}.folds);
  }
}
}  // namespace
}  // namespace curio
