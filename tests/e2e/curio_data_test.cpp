// SPDX-License-Identifier: MIT
// End-to-end tests of `curio-data generate`, run as a separate process into a temporary folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "support/tool_runner.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(CURIO_TEST_BIN_DIR) + "/curio-data";

std::string read_all(const fs::path& p) { return curio::testing::read_text(p); }

std::string shell_quote(const std::string& s) { return curio::testing::shell_quote(s); }

class CurioDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kTool)) << kTool << " is not built";
    dir_ = fs::temp_directory_path() /
           ("curio_data_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  using Result = curio::testing::ToolResult;

  Result run(const std::string& args) {
    return curio::testing::run_command(shell_quote(kTool) + " " + args, dir_);
  }

  /// Generates `count` small images into dir_/name; returns the folder.
  fs::path generate(const std::string& name, const std::string& extra = "") {
    const fs::path out = dir_ / name;
    const Result r =
        run("generate --split standard --count 3 --seed 11 --width 160 --height 120 "
            "--out " +
            shell_quote(out.string()) + " " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  fs::path dir_;
};

// Issue 30: a generation of 20 images or more estimates the whole from the first image
// (time and disk) and reports its progress.
TEST_F(CurioDataTest, ABigGenerationEstimatesItsSizeAndShowsProgress) {
  const fs::path out = dir_ / "big";
  const Result r =
      run("generate --split standard --count 20 --seed 3 --width 96 --height 64 "
          "--out " +
          shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rendering 20 images: the first took "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" MB in all"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rendered 2 of 20 images, about "), std::string::npos) << r.err;
}

TEST_F(CurioDataTest, GenerateWritesImagesAndScenes) {
  const fs::path out = generate("a");
  const nlohmann::json j = nlohmann::json::parse(read_all(out / "scenes.json"));
  EXPECT_EQ(j.at("schema"), "standard");
  for (const char* key : {"split", "version", "date", "license"})
    EXPECT_TRUE(j.at("info").contains(key)) << key;
  const auto& scenes = j.at("scenes");
  ASSERT_EQ(scenes.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& s = scenes[i];
    EXPECT_EQ(s.at("image_index"), i);
    EXPECT_EQ(s.at("split"), "train");
    const std::string name = s.at("image_filename");
    EXPECT_EQ(name, "standard_00000" + std::to_string(i) + ".png");
    const cv::Mat img = cv::imread((out / "images" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, 160);
    EXPECT_EQ(img.rows, 120);
    EXPECT_EQ(img.channels(), 3);
    EXPECT_EQ(s.at("image_size").at("width"), 160);
    EXPECT_EQ(s.at("image_size").at("height"), 120);
    const auto& objects = s.at("objects");
    EXPECT_GE(objects.size(), 5u);
    EXPECT_LE(objects.size(), 10u);
    for (const auto& o : objects) {
      for (const char* key :
           {"shape", "size", "color", "material", "3d_coords", "pixel_coords", "rotation", "bbox"})
        ASSERT_TRUE(o.contains(key)) << key;
      EXPECT_EQ(o.at("3d_coords").size(), 3u);
      EXPECT_EQ(o.at("pixel_coords").size(), 3u);
      ASSERT_EQ(o.at("bbox").size(), 4u);
      EXPECT_LE(o.at("bbox")[2].get<double>(), 160.0);
    }
    for (const char* rel : {"left", "right", "front", "behind"})
      EXPECT_EQ(s.at("relationships").at(rel).size(), objects.size()) << rel;
    for (const char* d : {"left", "right", "front", "behind", "above", "below"})
      EXPECT_EQ(s.at("directions").at(d).size(), 3u) << d;
  }
}

TEST_F(CurioDataTest, SameArgumentsGiveIdenticalFiles) {
  const fs::path a = generate("a", "--threads 1");
  const fs::path b = generate("b", "--threads 2");
  for (const char* f : {"scenes.json", "images/standard_000000.png", "images/standard_000002.png"})
    EXPECT_EQ(read_all(a / f), read_all(b / f)) << f;
  // --first-index picks up the same images.
  const fs::path c = dir_ / "c";
  const Result r =
      run("generate --split standard --count 2 --first-index 1 --seed 11 "
          "--width 160 --height 120 --out " +
          shell_quote(c.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_all(a / "images/standard_000002.png"), read_all(c / "images/standard_000002.png"));
  EXPECT_FALSE(fs::exists(c / "images/standard_000000.png"));
  // Another seed gives other images.
  const fs::path d = dir_ / "d";
  ASSERT_EQ(run("generate --split standard --count 1 --seed 12 --width 160 --height 120 --out " +
                shell_quote(d.string()))
                .exit_code,
            0);
  EXPECT_NE(read_all(a / "images/standard_000000.png"), read_all(d / "images/standard_000000.png"));
}

TEST_F(CurioDataTest, StatsReportsImagesPerSecond) {
  const fs::path out = dir_ / "s";
  const Result r = run("generate --split novel --count 2 --width 96 --height 64 --stats --out " +
                       shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("images/s"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(read_all(out / "scenes.json"));
  EXPECT_EQ(j.at("schema"), "novel");
  EXPECT_EQ(j.at("scenes")[0].at("image_filename"), "novel_000000.png");
}

TEST_F(CurioDataTest, HelpExitsZero) {
  Result r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("generate"), std::string::npos);
  r = run("generate --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("900"), std::string::npos) << "the default split sizes are documented";
  EXPECT_NE(r.out.find("--split"), std::string::npos);
}

TEST_F(CurioDataTest, BadSplitIsOneClearLine) {
  const Result r =
      run("generate --split fancy --count 1 --out " + shell_quote((dir_ / "x").string()));
  EXPECT_EQ(r.exit_code, 2);  // a value the option refuses: a usage error (docs/cli.md)
  EXPECT_NE(r.err.find("--split"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fancy"), std::string::npos) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x" / "scenes.json"));
}

TEST_F(CurioDataTest, MissingArgumentsFail) {
  // Usage errors (docs/cli.md): exit code 2.
  EXPECT_EQ(run("generate --split standard").exit_code, 2);
  EXPECT_EQ(run("").exit_code, 2);
}

}  // namespace
