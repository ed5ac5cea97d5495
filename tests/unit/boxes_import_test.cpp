// SPDX-License-Identifier: MIT
// Unit under test: import_boxes (ARID-format boxes and labels as a curio dataset).
#include <curio/engine/data/boxes_import.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/core/schema_io.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace {
namespace fs = std::filesystem;

class BoxesImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("curio_boxes_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "photos");
    // Two "photos": coloured blobs on a wall.
    for (int i = 0; i < 2; ++i) {
      cv::Mat img(120, 160, CV_8UC3, cv::Scalar(200, 200, 200));
      cv::rectangle(img, {10, 20}, {60, 90}, cv::Scalar(0, 0, 220), cv::FILLED);
      cv::circle(img, {115, 60}, 25, cv::Scalar(220, 60, 0), cv::FILLED);
      cv::imwrite((dir_ / "photos" / ("p" + std::to_string(i) + ".png")).string(), img);
    }
    schema_ = load_schema("arid");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string labels(const std::string& text) {
    std::ofstream(dir_ / "labels.json") << text;
    return (dir_ / "labels.json").string();
  }
  std::string error_of(const std::string& text) {
    try {
      import_boxes(labels(text), (dir_ / "photos").string(), *schema_, "arid",
                   (dir_ / "out").string());
    } catch (const ConfigError& e) {
      EXPECT_FALSE(fs::exists(dir_ / "out")) << "a failed import must leave nothing";
      return e.what();
    }
    return "no error";
  }
  static std::string object(const std::string& box, const std::string& obj,
                            const std::string& color, const std::string& material) {
    return "{\"bbox\": " + box + ", \"labels\": {\"object\": \"" + obj + "\", \"color\": \"" +
           color + "\", \"material\": \"" + material + "\"}}";
  }
  std::string good() const {
    const std::string objs = "[" + object("[10, 20, 61, 91]", "binder", "red", "paper") + ", " +
                             object("[90, 35, 141, 86]", "ball", "blue", "plastic") + "]";
    return "{\"images\": [{\"file\": \"p0.png\", \"objects\": " + objs +
           "}, {\"file\": \"p1.png\", \"objects\": " + objs + "}]}";
  }

  fs::path dir_;
  std::shared_ptr<const AttributeSchema> schema_;
};

// Issue 30: a schema given as a file travels with the dataset, so the dataset reads back
// from anywhere (the path as typed resolved only from the folder the import ran in).
TEST_F(BoxesImportTest, AFileSchemaTravelsWithTheDataset) {
  fs::create_directories(dir_ / "schemas");
  const fs::path mine = dir_ / "schemas" / "my_arid.yaml";
  fs::copy_file(fs::path(data_directory()) / "schemas" / "arid.yaml", mine);
  import_boxes(labels(good()), (dir_ / "photos").string(), *schema_, mine.string(),
               (dir_ / "out").string());
  EXPECT_TRUE(fs::exists(dir_ / "out" / "schema.yaml"));
  fs::remove_all(dir_ / "schemas");  // the original is gone: the copy is what is read
  fs::rename(dir_ / "out", dir_ / "moved");
  const Dataset d = load_dataset((dir_ / "moved").string(), "", "photos", true);
  EXPECT_EQ(d.size(), 2);
  EXPECT_EQ(d.schema->name, "arid");
}

TEST_F(BoxesImportTest, ImportsImagesBoxesAndLabels) {
  const auto s = import_boxes(labels(good()), (dir_ / "photos").string(), *schema_, "arid",
                              (dir_ / "out").string());
  EXPECT_EQ(s.images, 2);
  EXPECT_EQ(s.objects, 4);
  const Dataset d = load_dataset((dir_ / "out").string(), "", "photos", true);
  ASSERT_EQ(d.size(), 2);
  EXPECT_EQ(d.schema->name, "arid");
  EXPECT_EQ(d.scenes[0].width, 160);
  EXPECT_EQ(d.scenes[0].height, 120);
  const SceneObject& ball = d.scenes[1].objects[1];
  EXPECT_EQ(d.schema->concepts[d.schema->index_of("object")]
                .states[ball.states[d.schema->index_of("object")]],
            "ball");
  EXPECT_DOUBLE_EQ(ball.box.x1, 90);
  // Relationships come from the boxes: the ball (centre x 115.5) is right of the binder.
  EXPECT_EQ(d.scenes[0].related(0, Relation::right), std::vector<int>{1});
  EXPECT_TRUE(fs::exists(dir_ / "out/images/p1.png"));
}

TEST_F(BoxesImportTest, MalformedJsonIsLocated) {
  const std::string msg = error_of("{\"images\": [\n  {\"file\": \"p0.png\",, }]}");
  EXPECT_EQ(msg.rfind((dir_ / "labels.json").string() + ":2:", 0), 0u) << msg;
}

TEST_F(BoxesImportTest, MissingImage) {
  std::string text = good();
  text.replace(text.find("p1.png"), 6, "p9.png");
  EXPECT_EQ(error_of(text), "labels.json: images[1].file: image '" +
                                (dir_ / "photos/p9.png").string() +
                                "' does not exist or cannot be read");
}

TEST_F(BoxesImportTest, BoxOutsideTheImage) {
  std::string text = good();
  text.replace(text.find("[90, 35, 141, 86]"), 17, "[90, 35, 170, 86]");
  EXPECT_EQ(error_of(text),
            "labels.json: images[0].objects[1].bbox: [90, 35, 170, 86] is not a non-empty box "
            "inside the 160x120 image");
}

TEST_F(BoxesImportTest, UnknownState) {
  std::string text = good();
  text.replace(text.find("\"plastic\""), 9, "\"vinyl\"");
  EXPECT_EQ(error_of(text),
            "labels.json: images[0].objects[1].labels.material: unknown state "
            "'vinyl'; known: cloth, food, metal, plastic, glass, paper");
}

TEST_F(BoxesImportTest, MissingAndUnknownConcepts) {
  EXPECT_EQ(error_of("{\"images\": [{\"file\": \"p0.png\", \"objects\": [{\"bbox\": [1, 1, 5, 5], "
                     "\"labels\": {\"object\": \"ball\", \"color\": \"red\"}}]}]}"),
            "labels.json: images[0].objects[0].labels: missing a state for 'material'");
  EXPECT_EQ(error_of("{\"images\": [{\"file\": \"p0.png\", \"objects\": [{\"bbox\": [1, 1, 5, 5], "
                     "\"labels\": {\"shape\": \"ball\"}}]}]}"),
            "labels.json: images[0].objects[0].labels.shape: schema 'arid' has no concept 'shape'");
}

}  // namespace
}  // namespace curio
