// SPDX-License-Identifier: MIT
// Unit under test: rendering a split's subset (curio/engine/data/generate.hpp): the same
// arguments give the same files, and the splits of one seed are independent samples.
#include <curio/engine/data/generate.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace curio {
namespace {
namespace fs = std::filesystem;

class GenerateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("curio_generate_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Renders 12 tiny test images of `split` and returns its scenes.json.
  std::string render(const std::string& split, const std::string& name) {
    RenderSettings settings;
    settings.threads = 2;
    render_subset(split, "test", 2018, 12, 24, 16, settings, (dir_ / name).string());
    std::ifstream in(dir_ / name / "scenes.json");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static std::vector<size_t> object_counts(const std::string& scenes) {
    std::vector<size_t> n;
    const nlohmann::json file = nlohmann::json::parse(scenes);  // outlives the loop
    for (const auto& s : file.at("scenes")) n.push_back(s.at("objects").size());
    return n;
  }
  fs::path dir_;
};

TEST_F(GenerateTest, TheSplitsOfOneSeedAreIndependentSamples) {
  const std::string standard = render("standard", "a");
  EXPECT_EQ(standard, render("standard", "b")) << "same arguments, same scenes";
  const std::vector<size_t> s = object_counts(standard);
  const std::vector<size_t> m = object_counts(render("mixed", "m"));
  const std::vector<size_t> n = object_counts(render("novel", "n"));
  ASSERT_EQ(s.size(), 12u);
  // Before renderer revision r3 all three had the same count at every index.
  EXPECT_NE(s, m);
  EXPECT_NE(s, n);
  EXPECT_NE(m, n);
  EXPECT_NE(split_stream("standard"), split_stream("mixed"));
}

}  // namespace
}  // namespace curio
