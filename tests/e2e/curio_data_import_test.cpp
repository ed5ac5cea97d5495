// SPDX-License-Identifier: MIT
// End to end: curio-data import-clevr and import-boxes from the command line.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& args) {
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-data " + args,
      fs::temp_directory_path() / ("curio_data_import_io_" + std::to_string(::getpid())));
  return {r.exit_code, r.all()};
}

const std::string kReal = CURIO_TEST_DATA_DIR "/clevr-real";

TEST(CurioDataImportTest, ImportClevrWritesADatasetWithBoxes) {
  const fs::path out =
      fs::temp_directory_path() / ("curio_import_clevr_" + std::to_string(::getpid()));
  const Result r = run("import-clevr --scenes " + kReal + "/scenes.json --images " + kReal +
                       "/images --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("imported 30 scenes, 175 objects"), std::string::npos) << r.output;
  std::ifstream in(out / "scenes.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["schema"], "clevr");
  ASSERT_EQ(j["scenes"].size(), 30u);
  for (const auto& s : j["scenes"])
    for (const auto& o : s["objects"]) {
      ASSERT_EQ(o["bbox"].size(), 4u);
      const double x1 = o["bbox"][0], y1 = o["bbox"][1], x2 = o["bbox"][2], y2 = o["bbox"][3];
      // The box contains the object's projected centre (pixel_coords).
      EXPECT_LE(x1, o["pixel_coords"][0].get<double>());
      EXPECT_GE(x2, o["pixel_coords"][0].get<double>());
      EXPECT_LE(y1, o["pixel_coords"][1].get<double>());
      EXPECT_GE(y2, o["pixel_coords"][1].get<double>());
    }
  EXPECT_TRUE(fs::exists(out / "images/CLEVR_train_000123.png"));
  fs::remove_all(out);
}

TEST(CurioDataImportTest, BadInputGivesOneLineAndExitCode1) {
  const Result missing = run("import-clevr --scenes /nonexistent.json --images . --out /tmp/x");
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(missing.output,
            "curio-data: /nonexistent.json: cannot read file: No such file or directory\n");
  const Result schema =
      run("import-boxes --labels /nonexistent.json --images . --schema nope "
          "--out /tmp/x");
  EXPECT_EQ(schema.code, 1);
  EXPECT_EQ(schema.output.rfind("curio-data: no schema named 'nope'; available: ", 0), 0u)
      << schema.output;
  EXPECT_EQ(run("import-boxes --help").code, 0);
}

}  // namespace
