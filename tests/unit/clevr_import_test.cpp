// SPDX-License-Identifier: MIT
// Unit under test: the real-CLEVR importer (per-image camera fit and boxes) on the real
// CLEVR v1.0 renders.
#include <curio/engine/data/clevr_import.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <curio/engine/data/dataset.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>

namespace curio {
namespace {
namespace fs = std::filesystem;

const std::string kClevrData = CURIO_TEST_DATA_DIR "/clevr-real";

std::vector<std::vector<ClevrObjectGeometry>> real_geometry() {
  const auto j = nlohmann::json::parse(read_file(kClevrData + "/scenes.json"));
  std::vector<std::vector<ClevrObjectGeometry>> out;
  for (const auto& s : j["scenes"]) {
    std::vector<ClevrObjectGeometry> g;
    for (const auto& o : s["objects"]) {
      ClevrObjectGeometry x;
      x.shape = o["shape"];
      const auto p = o["3d_coords"].get<std::vector<double>>();
      const auto px = o["pixel_coords"].get<std::vector<double>>();
      x.position = {p[0], p[1], p[2]};
      x.pixel = {px[0], px[1], px[2]};
      x.rotation = o["rotation"];
      g.push_back(x);
    }
    out.push_back(g);
  }
  return out;
}

TEST(ClevrImportTest, CameraFitReachesTheRoundingFloor) {
  // pixel_coords are rounded to integers, so the residual cannot go below ~0.4 px (rms).
  for (const auto& scene : real_geometry()) {
    const CameraFit fit = fit_clevr_camera(scene);
    EXPECT_LT(fit.rms_px, 0.75);
    EXPECT_LT(fit.max_px, 1.0);
    // The jitter is U(-0.5, 0.5) per coordinate around CLEVR's base camera.
    EXPECT_NEAR(fit.center[0], 7.48113, 0.6);
    EXPECT_NEAR(fit.center[1], -6.50764, 0.6);
    EXPECT_NEAR(fit.center[2], 5.34367, 0.6);
  }
}

double iou(const std::array<double, 4>& a, const cv::Rect& b) {
  const double ix = std::min(a[2], double(b.x + b.width)) - std::max(a[0], double(b.x));
  const double iy = std::min(a[3], double(b.y + b.height)) - std::max(a[1], double(b.y));
  if (ix <= 0 || iy <= 0) return 0;
  const double inter = ix * iy;
  return inter / ((a[2] - a[0]) * (a[3] - a[1]) + b.area() - inter);
}

TEST(ClevrImportTest, BoxesHugTheRenderedObjects) {
  const fs::path out =
      fs::temp_directory_path() / ("curio_clevr_import_" + std::to_string(::getpid()));
  const ClevrImportSummary summary =
      import_clevr(kClevrData + "/scenes.json", kClevrData + "/images", out.string());
  EXPECT_EQ(summary.scenes, 30);
  EXPECT_EQ(summary.objects, 175);
  EXPECT_LT(summary.median_rms_px, 0.6);

  const Dataset d = load_dataset(out.string(), "", "real", true);
  ASSERT_EQ(d.size(), 30);
  EXPECT_EQ(d.schema->name, "clevr");
  const auto original = nlohmann::json::parse(read_file(kClevrData + "/scenes.json"));
  const int shape = d.schema->index_of("shape"), color = d.schema->index_of("color"),
            material = d.schema->index_of("material");
  std::map<std::string, std::vector<double>> ious;
  for (int i = 0; i < d.size(); ++i) {
    const auto& objs = original["scenes"][i]["objects"];
    ASSERT_EQ(d.scenes[i].num_objects(), static_cast<int>(objs.size()));
    const cv::Mat img = cv::imread(d.view.images[i].image_path, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty());
    cv::Mat hsv;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    for (int k = 0; k < d.scenes[i].num_objects(); ++k) {
      const SceneObject& o = d.scenes[i].objects[k];
      // Objects kept in their original order, with their attributes.
      EXPECT_EQ(d.schema->concepts[shape].states[o.states[shape]], objs[k]["shape"]);
      const std::string c = d.schema->concepts[color].states[o.states[color]];
      EXPECT_EQ(c, objs[k]["color"]);
      const Box& b = o.box;
      bool isolated = true;
      for (int j = 0; j < d.scenes[i].num_objects(); ++j)
        if (j != k && curio::iou(b, d.scenes[i].objects[j].box) > 0.0) isolated = false;
      // The yardstick of docs/semantics.md, Boxes: the saturated-colour blob of isolated, non-gray
      // rubber objects (metal reflects its surroundings).
      if (!isolated || c == "gray" ||
          d.schema->concepts[material].states[o.states[material]] != "rubber")
        continue;
      const cv::Rect roi =
          cv::Rect(int(b.x1) - 8, int(b.y1) - 8, int(b.width()) + 16, int(b.height()) + 16) &
          cv::Rect(0, 0, img.cols, img.rows);
      cv::Mat mask;
      cv::inRange(hsv(roi), cv::Scalar(0, 90, 30), cv::Scalar(180, 255, 255), mask);
      const cv::Rect blob = cv::boundingRect(mask);
      if (blob.area() == 0) continue;
      ious[objs[k]["shape"]].push_back(
          iou({b.x1, b.y1, b.x2, b.y2}, blob + cv::Point(roi.x, roi.y)));
    }
  }
  int measured = 0;
  for (auto& [s, v] : ious) {
    std::sort(v.begin(), v.end());
    measured += static_cast<int>(v.size());
    EXPECT_GT(v[v.size() / 2], 0.85) << s << " median IoU over " << v.size() << " objects";
    std::printf("%s: median IoU %.3f over %zu isolated rubber objects\n", s.c_str(),
                v[v.size() / 2], v.size());
  }
  EXPECT_GE(measured, 10);
  fs::remove_all(out);
}

TEST(ClevrImportTest, MissingImageIsALocatedErrorAndLeavesNothing) {
  const fs::path out =
      fs::temp_directory_path() / ("curio_clevr_bad_" + std::to_string(::getpid()));
  try {
    import_clevr(kClevrData + "/scenes.json", "/nonexistent", out.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scenes.json: scenes[0]: image '/nonexistent/CLEVR_train_000005.png' not found");
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace curio
