// SPDX-License-Identifier: MIT
// Hostile inputs to curio-data import-clevr / import-boxes / generate: output directories
// that hold other data, paths that leave --out, images and numbers that are not what they
// claim. Each is refused with one line, a non-zero exit, and nothing written or removed.
#include <sys/stat.h>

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
using nlohmann::json;

const fs::path kReal = fs::path(CURIO_TEST_DATA_DIR) / "clevr-real";

void write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

class HostileImport : public ::testing::Test {
 protected:
  HostileImport() : scratch_("curio_hostile_import") {
    // Two real scenes and their renders.
    json all = json::parse(read_text(kReal / "scenes.json"));
    scenes_ = all;
    scenes_["scenes"] = json::array({all["scenes"][0], all["scenes"][1]});
    for (const auto& s : scenes_["scenes"])
      fs::copy_file(kReal / "images" / s["image_filename"].get<std::string>(),
                    images() / s["image_filename"].get<std::string>(),
                    fs::copy_options::overwrite_existing);
  }
  fs::path dir() const { return scratch_.path(); }
  fs::path images() const {
    fs::create_directories(dir() / "images");
    return dir() / "images";
  }
  curio::testing::Outcome import_clevr(const json& scenes, const fs::path& out,
                                       const std::string& extra = "") {
    write(dir() / "scenes.json", scenes.dump());
    return curio::testing::run_tool("curio-data",
                                    "import-clevr --scenes " + q(dir() / "scenes.json") +
                                        " --images " + q(images()) + " --out " + q(out) + extra,
                                    dir());
  }
  // Expects a refusal whose one line contains `needle`, and no dataset at `out`.
  void expect_refused(const json& scenes, const std::string& needle) {
    const fs::path out = dir() / "out";
    const auto r = import_clevr(scenes, out);
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "a refused import left " << out;
    for (const auto& e : fs::directory_iterator(dir()))
      EXPECT_EQ(e.path().string().find(".partial."), std::string::npos) << e.path();
  }
  curio::testing::ScratchDir scratch_;
  json scenes_;
};

TEST_F(HostileImport, ANonEmptyOutIsNeverEmptied) {
  const fs::path out = dir() / "mine";
  write(out / "thesis.tex", "years of work");
  const auto before = snapshot(out);
  for (const std::string extra : {"", " --force"}) {
    const auto r = import_clevr(scenes_, out, extra);
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("is not empty and was not written by curio"), std::string::npos) << r.out;
    EXPECT_EQ(snapshot(out), before) << extra;
  }
  // The same for import-boxes.
  write(dir() / "labels.json", R"({"images": []})");
  const auto b = curio::testing::run_tool("curio-data",
                                          "import-boxes --labels " + q(dir() / "labels.json") +
                                              " --images " + q(images()) + " --out " + q(out),
                                          dir());
  EXPECT_EQ(b.code, 1) << b.out;
  EXPECT_EQ(snapshot(out), before);
}

TEST_F(HostileImport, ForceReplacesOnlyAnEarlierCurioDataset) {
  const fs::path out = dir() / "ds";
  ASSERT_EQ(import_clevr(scenes_, out).code, 0);
  const auto again = import_clevr(scenes_, out);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.out.find("pass --force"), std::string::npos) << again.out;
  json one = scenes_;
  one["scenes"].erase(1);
  ASSERT_EQ(import_clevr(one, out, " --force").code, 0);
  EXPECT_EQ(json::parse(read_text(out / "scenes.json"))["scenes"].size(), 1u);
  EXPECT_EQ(std::distance(fs::directory_iterator(out / "images"), fs::directory_iterator()), 1)
      << "the replaced dataset's images are gone";
}

TEST_F(HostileImport, AnEmptyOutIsUsed) {
  fs::create_directories(dir() / "empty");
  EXPECT_EQ(import_clevr(scenes_, dir() / "empty").code, 0);
  EXPECT_TRUE(fs::exists(dir() / "empty" / "scenes.json"));
}

TEST_F(HostileImport, ImageNamesCannotLeaveOut) {
  write(dir() / "x.png",
        read_text(images() / scenes_["scenes"][0]["image_filename"].get<std::string>()));
  json s = scenes_;
  s["scenes"][0]["image_filename"] = "../x.png";
  expect_refused(s, "expected a plain file name");
  EXPECT_FALSE(fs::exists(dir().parent_path() / "x.png"));
  s["scenes"][0]["image_filename"] = "/etc/passwd";
  const auto passwd = read_text("/etc/passwd");
  expect_refused(s, "expected a plain file name");
  EXPECT_EQ(read_text("/etc/passwd"), passwd);
}

TEST_F(HostileImport, ImagesThatAreNotWhatTheyClaim) {
  const std::string name = scenes_["scenes"][1]["image_filename"];
  const std::string png = read_text(images() / name);
  write(images() / name, "");
  expect_refused(scenes_, "is empty (0 bytes)");
  write(images() / name, png.substr(0, png.size() / 2));
  expect_refused(scenes_, "is truncated or corrupt");
  write(images() / name, "this is not a PNG\n");
  expect_refused(scenes_, "neither a PNG nor a JPEG");
  // Not a file: opening a named pipe would wait for a writer for ever.
  fs::remove(images() / name);
  ASSERT_EQ(::mkfifo((images() / name).c_str(), 0644), 0);
  expect_refused(scenes_, "' is a named pipe (FIFO), not an image file");
  fs::remove(images() / name);
  fs::create_directory(images() / name);
  expect_refused(scenes_, "' is a directory, not an image file");
  fs::remove(images() / name);
  std::string huge = png.substr(0, 33);
  for (int k : {16, 20}) {  // IHDR width and height: 1,000,000 each
    huge[k] = 0, huge[k + 1] = 0x0f, huge[k + 2] = 0x42, huge[k + 3] = 0x40;
  }
  write(images() / name, huge);
  expect_refused(scenes_, "header claims 1000000 x 1000000 pixels");
  // Within the side limit but a gigabyte decoded: 16384 x 16384 from a 33-byte header.
  for (int k : {16, 20}) huge[k] = 0, huge[k + 1] = 0, huge[k + 2] = 0x40, huge[k + 3] = 0x00;
  write(images() / name, huge);
  expect_refused(scenes_, "is 16384 x 16384 pixels by its header, more than curio decodes");
  // A decodable image of the wrong size for a CLEVR render.
  cv::imwrite((images() / name).string(), cv::Mat(10, 12, CV_8UC3, cv::Scalar(1, 2, 3)));
  expect_refused(scenes_, "is 12 x 10 pixels; CLEVR v1.0 renders are 480 x 320");
}

TEST_F(HostileImport, FieldsOutsideTheirDomain) {
  json s = scenes_;
  s["scenes"][0]["objects"][0]["size"] = "gigantic";
  expect_refused(s, "unknown size 'gigantic'");
  s = scenes_;
  s["scenes"][1]["image_index"] = s["scenes"][0]["image_index"];
  expect_refused(s, "repeats scenes[0]");
  s = scenes_;
  s["scenes"][0]["relationships"]["left"][0] = json::array({9999});
  expect_refused(s, "object index 9999 out of range");
  s = scenes_;
  s["scenes"][0]["objects"][0]["3d_coords"][0] = 1e308;
  expect_refused(s, "3d_coords: expected numbers within");
  s = scenes_;
  s["scenes"][0]["objects"][0]["pixel_coords"][0] =
      944.0 + s["scenes"][0]["objects"][0]["pixel_coords"][0].get<double>();
  expect_refused(s, "the camera fitted to its pixel_coords misses an object by");
}

TEST_F(HostileImport, NumbersBeyondDoubleAreLocated) {
  write(dir() / "scenes.json",
        "{\"scenes\": [{\"image_index\": 1e400, \"image_filename\": \"a.png\", "
        "\"objects\": []}]}");
  const auto r =
      curio::testing::run_tool("curio-data",
                               "import-clevr --scenes " + q(dir() / "scenes.json") + " --images " +
                                   q(images()) + " --out " + q(dir() / "o"),
                               dir());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("scenes.json:1:29: number 1e400 is beyond the range of a double"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("nlohmann"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir() / "o"));
}

TEST_F(HostileImport, BoxesFilesCannotLeaveImages) {
  write(
      dir() / "labels.json",
      R"({"images": [{"file": "../../../etc/passwd", "objects": [{"bbox": [0, 0, 1, 1], "labels": {}}]}]})");
  const auto r =
      curio::testing::run_tool("curio-data",
                               "import-boxes --labels " + q(dir() / "labels.json") + " --images " +
                                   q(images()) + " --out " + q(dir() / "o"),
                               dir());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("expected a path inside --images"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir() / "o"));
}

TEST_F(HostileImport, GenerateRefusesAForeignOut) {
  write(dir() / "g" / "notes.txt", "mine");
  const auto r = curio::testing::run_tool(
      "curio-data",
      "generate --split standard --count 1 --width 32 --height 32 --out " + q(dir() / "g"), dir());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(read_text(dir() / "g" / "notes.txt"), "mine");
}

}  // namespace
