// SPDX-License-Identifier: MIT
// Unit under test: the true-label request behind "Ours-Partial" (curio/engine/run/pretrain.hpp)
// and the experiment file's pretrain: section.
#include <curio/engine/run/pretrain.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "support/fixtures.hpp"

namespace curio {
namespace {
namespace fs = std::filesystem;

// The Mixed schema: Standard's states plus new ones, in another order of colours' tail.
std::shared_ptr<const AttributeSchema> mixed_schema() {
  auto s = std::make_shared<AttributeSchema>();
  s->name = "mixed";
  s->concepts = {
      {"size", {"large", "small"}},
      {"color",
       {"gray", "red", "blue", "green", "yellow", "purple", "pink", "brown", "cyan", "orange"}},
      {"material", {"rubber", "metal"}},
      {"shape", {"cube", "sphere", "cylinder", "cuboid", "bowl", "cone"}}};
  s->noun = 3;
  return s;
}

Dataset standard_dataset() {
  Dataset d;
  d.name = "standard_train";
  d.schema = testing::standard_schema();
  d.scenes.push_back(testing::four_object_scene());
  d.view.images.resize(1);
  return d;
}

TEST(PretrainTest, TrueLabelsAreMappedByStateName) {
  const Dataset d = standard_dataset();
  const auto mixed = mixed_schema();
  const TrainingRequest r = true_label_request(d, *mixed, "pretrain");
  ASSERT_EQ(r.examples.size(), 4u);
  EXPECT_EQ(r.concept_active, (std::vector<bool>{true, true, true, true}));
  for (size_t k = 0; k < 4; ++k) {
    const TrainingExample& ex = r.examples[k];
    EXPECT_EQ(ex.image, &d.view.images[0]);
    EXPECT_EQ(ex.object, static_cast<int>(k));
    for (int a = 0; a < 4; ++a) {
      const std::string truth = d.schema->concepts[a].states[d.scenes[0].objects[k].states[a]];
      ASSERT_GE(ex.labels[a], 0);
      EXPECT_EQ(mixed->concepts[a].states[ex.labels[a]], truth) << "object " << k;
    }
  }
}

TEST(PretrainTest, AConceptTheSourceLacksGetsNoLabels) {
  const Dataset d = standard_dataset();
  auto target = std::make_shared<AttributeSchema>(*mixed_schema());
  target->concepts.push_back({"texture", {"plain", "striped"}});
  const TrainingRequest r = true_label_request(d, *target, "pretrain");
  EXPECT_EQ(r.concept_active, (std::vector<bool>{true, true, true, true, false}));
  for (const auto& ex : r.examples) EXPECT_EQ(ex.labels[4], -1);
}

TEST(PretrainTest, ASourceStateTheTargetLacksIsAnError) {
  Dataset d = standard_dataset();
  auto narrow = std::make_shared<AttributeSchema>(*testing::standard_schema());
  narrow->name = "narrow";
  narrow->concepts[1].states = {"gray", "red", "blue"};  // no green, yellow, purple
  try {
    true_label_request(d, *narrow, "pretrain");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("color 'green'"), std::string::npos) << m;  // first missing state
    EXPECT_NE(m.find("standard_train"), std::string::npos) << m;
    EXPECT_NE(m.find("schema narrow"), std::string::npos) << m;
  }
}

class PretrainSectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("curio_pretrain_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& pretrain) {
    const fs::path p = dir_ / "e.yaml";
    std::ofstream(p) << "schema_version: 1\nexperiment: p\n"
                        "datasets:\n  src: {path: a}\n  dst: {path: b}\n"
                        "evaluate: [dst]\nvision: {type: blind}\n"
                        "policies: [{type: random}]\n"
                     << pretrain;
    return p.string();
  }
  std::string error_of(const std::string& pretrain) {
    try {
      load_experiment(write(pretrain), {});
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(PretrainSectionTest, DefaultsAndValues) {
  const Experiment none = load_experiment(write(""), {});
  EXPECT_FALSE(none.vision_pretraining.present);
  const Experiment e = load_experiment(write("pretrain: {dataset: src, steps: 20}\n"), {});
  EXPECT_TRUE(e.vision_pretraining.present);
  EXPECT_EQ(e.vision_pretraining.dataset, "src");
  EXPECT_EQ(e.vision_pretraining.steps, 20);
  EXPECT_DOUBLE_EQ(e.vision_pretraining.learning_rate, 3e-4);
}

TEST_F(PretrainSectionTest, BadValuesAreLocated) {
  EXPECT_NE(error_of("pretrain: {dataset: nope}\n").find("e.yaml:9"), std::string::npos);
  EXPECT_NE(error_of("pretrain: {dataset: nope}\n").find("no dataset named 'nope'"),
            std::string::npos);
  EXPECT_NE(error_of("pretrain: {steps: 5}\n").find("dataset"), std::string::npos);
  EXPECT_NE(error_of("pretrain: {dataset: src, steps: 0}\n").find("steps"), std::string::npos);
  EXPECT_NE(error_of("pretrain: {dataset: src, rate: 1}\n").find("unknown key 'rate'"),
            std::string::npos)
      << error_of("pretrain: {dataset: src, rate: 1}\n");
}

}  // namespace
}  // namespace curio
