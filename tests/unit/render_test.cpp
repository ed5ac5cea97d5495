// SPDX-License-Identifier: MIT
// Tests of the dataset renderer: CLEVR's sampling rules, the camera, boxes, determinism and
// what the rendered pixels show.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <curio/render/render.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

namespace curio::render {
namespace {

double dot2(const Point3& a, double dx, double dy) { return a[0] * dx + a[1] * dy; }

std::vector<SampledScene> sample_many(const std::string& split, int n, uint64_t seed) {
  const SplitSpec spec = split_spec(split);
  std::vector<SampledScene> scenes;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng(seed).derive(static_cast<uint64_t>(i));
    scenes.push_back(sample_scene(spec, rng));
  }
  return scenes;
}

// ---- vocabulary -----------------------------------------------------------------------------

TEST(RenderVocabulary, SplitsMatchTheDesign) {
  const SplitSpec standard = split_spec("standard");
  EXPECT_EQ(standard.shapes, (std::vector<Shape>{Shape::cube, Shape::sphere, Shape::cylinder}));
  EXPECT_EQ(standard.colors,
            (std::vector<std::string>{"gray", "red", "blue", "green", "yellow", "purple"}));
  const SplitSpec novel = split_spec("novel");
  EXPECT_EQ(novel.shapes, (std::vector<Shape>{Shape::cuboid, Shape::bowl, Shape::cone}));
  EXPECT_EQ(novel.colors, (std::vector<std::string>{"pink", "brown", "cyan", "orange"}));
  const SplitSpec mixed = split_spec("mixed");
  EXPECT_EQ(mixed.shapes.size(), 6u);
  EXPECT_EQ(mixed.colors.size(), 10u);
  for (const SplitSpec& s : {standard, novel, mixed}) {
    EXPECT_EQ(s.materials, (std::vector<Material>{Material::rubber, Material::metal}));
    EXPECT_EQ(s.sizes, (std::vector<std::string>{"large", "small"}));
  }
  EXPECT_THROW(split_spec("clevr"), std::invalid_argument);
}

TEST(RenderVocabulary, PaletteHasClevrValues) {
  ASSERT_EQ(palette().size(), 10u);
  const PaletteColor* red = find_color("red");
  ASSERT_NE(red, nullptr);
  EXPECT_EQ(red->srgb, (std::array<uint8_t, 3>{173, 35, 35}));
  EXPECT_EQ(find_color("cyan")->srgb, (std::array<uint8_t, 3>{41, 208, 208}));
  EXPECT_EQ(find_color("yellow")->srgb, (std::array<uint8_t, 3>{255, 238, 51}));
  EXPECT_NE(find_color("pink"), nullptr);
  EXPECT_NE(find_color("orange"), nullptr);
  EXPECT_EQ(find_color("magenta"), nullptr);
  Shape shape;
  EXPECT_TRUE(parse_shape("bowl", &shape));
  EXPECT_EQ(shape, Shape::bowl);
  EXPECT_FALSE(parse_shape("torus", &shape));
}

// ---- sampling -------------------------------------------------------------------------------

class SamplingRules : public ::testing::TestWithParam<std::string> {};

TEST_P(SamplingRules, HoldOnManyScenes) {
  const SplitSpec spec = split_spec(GetParam());
  const std::set<Shape> shapes(spec.shapes.begin(), spec.shapes.end());
  const std::set<std::string> colors(spec.colors.begin(), spec.colors.end());
  const Directions dirs = base_directions();
  std::set<int> counts_seen;
  int objects_seen = 0;
  for (const SampledScene& scene : sample_many(GetParam(), 40, 17)) {
    const int n = static_cast<int>(scene.objects.size());
    counts_seen.insert(n);
    ASSERT_GE(n, 5);
    ASSERT_LE(n, 10);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(scene.camera_center[k] - kBaseCameraCenter[k]), 0.5);
      for (int l = 0; l < kNumLamps; ++l)
        EXPECT_LE(std::abs(scene.lamp_positions[l][k] - base_lamp_positions()[l][k]), 1.0);
    }
    for (int i = 0; i < n; ++i) {
      const SampledObject& a = scene.objects[i];
      ++objects_seen;
      EXPECT_TRUE(shapes.count(a.shape)) << shape_name(a.shape);
      EXPECT_TRUE(colors.count(a.color)) << a.color;
      EXPECT_EQ(a.srgb, find_color(a.color)->srgb);
      EXPECT_EQ(a.radius, a.size == "large" ? kLargeRadius : kSmallRadius) << a.size;
      EXPECT_EQ(a.position[2], a.radius);  // the centre sits at height r
      EXPECT_LE(std::abs(a.position[0]), 3.0);
      EXPECT_LE(std::abs(a.position[1]), 3.0);
      EXPECT_GE(a.rotation, 0.0);
      EXPECT_LT(a.rotation, 360.0);
      for (int j = 0; j < i; ++j) {
        const SampledObject& b = scene.objects[j];
        const double dx = a.position[0] - b.position[0], dy = a.position[1] - b.position[1];
        EXPECT_GE(std::hypot(dx, dy) - a.radius - b.radius, 0.25) << "objects " << j << ", " << i;
        EXPECT_GE(std::abs(dot2(dirs.left, dx, dy)), 0.4) << "objects " << j << ", " << i;
        EXPECT_GE(std::abs(dot2(dirs.behind, dx, dy)), 0.4) << "objects " << j << ", " << i;
      }
    }
    const std::vector<int> visible = visible_pixel_counts(scene, 480, 320);
    for (int i = 0; i < n; ++i) EXPECT_GE(visible[i], 200) << "object " << i;
  }
  // 40 scenes cover most counts, and the split's whole vocabulary shows up.
  EXPECT_GE(counts_seen.size(), 5u);
  EXPECT_GT(objects_seen, 200);
}

INSTANTIATE_TEST_SUITE_P(AllSplits, SamplingRules, ::testing::Values("standard", "novel", "mixed"));

TEST(Sampling, UsesTheWholeVocabulary) {
  const SplitSpec spec = split_spec("mixed");
  std::set<Shape> shapes;
  std::set<std::string> colors, sizes;
  std::set<Material> materials;
  for (const SampledScene& scene : sample_many("mixed", 30, 5))
    for (const auto& o : scene.objects) {
      shapes.insert(o.shape);
      colors.insert(o.color);
      sizes.insert(o.size);
      materials.insert(o.material);
    }
  EXPECT_EQ(shapes.size(), spec.shapes.size());
  EXPECT_EQ(colors.size(), spec.colors.size());
  EXPECT_EQ(sizes.size(), 2u);
  EXPECT_EQ(materials.size(), 2u);
}

TEST(Sampling, VisibilityCheckRejectsHiddenObjects) {
  // With an impossible visibility demand no placement passes and the safety valve fires.
  SamplingOptions opt;
  opt.min_pixels = 480 * 320;
  opt.max_placements = 5;
  Rng rng(1);
  EXPECT_THROW(sample_scene(split_spec("standard"), rng, opt), std::runtime_error);
}

// ---- directions and relationships -----------------------------------------------------------

TEST(Relationships, FollowClevr) {
  const Directions d = base_directions();
  EXPECT_NEAR(d.right[0], 0.656311, 1e-5);
  EXPECT_NEAR(d.right[1], 0.754490, 1e-5);
  EXPECT_NEAR(d.behind[0], -0.754490, 1e-5);
  EXPECT_NEAR(d.behind[1], 0.656311, 1e-5);
  for (const SampledScene& scene : sample_many("standard", 10, 3)) {
    const Relationships rel = compute_relationships(scene.objects);
    const int n = static_cast<int>(scene.objects.size());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        auto has = [&](const std::vector<std::vector<int>>& t) {
          return std::count(t[i].begin(), t[i].end(), j) == 1;
        };
        // margin 0.4 > eps 0.2: every pair is in exactly one of each opposite pair.
        EXPECT_NE(has(rel.left), has(rel.right));
        EXPECT_NE(has(rel.front), has(rel.behind));
        const double dx = scene.objects[j].position[0] - scene.objects[i].position[0];
        const double dy = scene.objects[j].position[1] - scene.objects[i].position[1];
        EXPECT_EQ(has(rel.left), dot2(d.left, dx, dy) > 0.2);
      }
    for (int i = 0; i < n; ++i) EXPECT_TRUE(std::is_sorted(rel.left[i].begin(), rel.left[i].end()));
  }
}

// ---- camera and boxes -----------------------------------------------------------------------

SampledObject clevr_object(Shape shape, double radius, double x, double y, double rotation) {
  SampledObject o;
  o.shape = shape;
  o.radius = radius;
  o.size = radius == kLargeRadius ? "large" : "small";
  o.position = {x, y, radius};
  o.rotation = rotation;
  o.color = "gray";
  o.srgb = find_color("gray")->srgb;
  return o;
}

TEST(Camera, ReproducesClevrTrain125Boxes) {
  // docs/semantics.md, Boxes (worked example): CLEVR_train_000125 with its fitted camera. The 3-D
  // coordinates and rotations are that scene's, from CLEVR v1.0's train scene file.
  const Camera cam = look_at_camera({7.1228, -6.2403, 5.4542}, 480, 320);
  EXPECT_NEAR(cam.focal, 525.0, 1e-12);
  struct Case {
    SampledObject obj;
    Box expected;
    std::array<double, 3> pixel;
  };
  const double s = kSmallRadius, l = kLargeRadius;
  const std::vector<Case> cases = {
      {clevr_object(Shape::cylinder, s, 2.988006353378296, -2.313722610473633, 286.6438292177799),
       {231.3, 236.0, 281.6, 306.8},
       {256, 271, 7.484341621398926}},
      {clevr_object(Shape::cylinder, s, 0.7951495051383972, -1.5522726774215698, 113.6095494039343),
       {183.1, 161.5, 223.8, 216.0},
       {204, 188, 9.348644256591797}},
      {clevr_object(Shape::sphere, s, -0.4365919232368469, 2.0628280639648438, 248.44102880885774),
       {279.2, 95.6, 309.5, 125.8},
       {294, 111, 12.216415405273438}},
      {clevr_object(Shape::cube, l, 2.1460506916046143, 2.672358274459839, 184.75955635813102),
       {359.8, 80.2, 464.6, 176.0},
       {408, 127, 10.706514358520508}},
      {clevr_object(Shape::cube, l, -2.8476641178131104, -1.6575547456741333, 290.2368880878894),
       {56.2, 63.7, 138.4, 156.5},
       {97, 108, 11.488411903381348}},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Box b = project_box(cases[i].obj, cam, BoxModel::clevr_corners);
    EXPECT_NEAR(b.x1, cases[i].expected.x1, 1.0) << "object " << i;
    EXPECT_NEAR(b.y1, cases[i].expected.y1, 1.0) << "object " << i;
    EXPECT_NEAR(b.x2, cases[i].expected.x2, 1.0) << "object " << i;
    EXPECT_NEAR(b.y2, cases[i].expected.y2, 1.0) << "object " << i;
    const auto pc = pixel_coords(cases[i].obj, cam);
    EXPECT_NEAR(pc[0], cases[i].pixel[0], 1.0) << "object " << i;
    EXPECT_NEAR(pc[1], cases[i].pixel[1], 1.0) << "object " << i;
    EXPECT_NEAR(pc[2], cases[i].pixel[2], 0.01) << "object " << i;
    EXPECT_EQ(pc[0], std::round(pc[0]));
    // The drawn (rounded) geometry lies inside CLEVR's sharp-corner box.
    const Box r = project_box(cases[i].obj, cam, BoxModel::rendered);
    EXPECT_GE(r.x1, b.x1 - 1e-9);
    EXPECT_LE(r.x2, b.x2 + 1e-9);
  }
}

TEST(Camera, ScalesWithWidth) {
  const Camera a = look_at_camera(kBaseCameraCenter, 480, 320);
  const Camera b = look_at_camera(kBaseCameraCenter, 160, 120);
  EXPECT_NEAR(b.focal, 175.0, 1e-12);
  EXPECT_EQ(b.cx, 80.0);
  EXPECT_EQ(b.cy, 60.0);
  const Point3 pa = a.project({1, 1, 0.5}), pb = b.project({1, 1, 0.5});
  EXPECT_NEAR((pb[0] - b.cx) * 3, pa[0] - a.cx, 1e-9);
  EXPECT_NEAR(pa[2], pb[2], 1e-12);
}

// Every shape, a few yaws: the rendered box hugs the id-buffer silhouette of a lone object.
TEST(Boxes, EncloseTheDrawnSilhouetteTightly) {
  for (int s = 0; s < kNumShapes; ++s) {
    for (double yaw : {0.3, 2.0, 4.4}) {
      SampledScene scene;
      scene.camera_center = kBaseCameraCenter;
      scene.lamp_positions = base_lamp_positions();
      scene.objects = {clevr_object(static_cast<Shape>(s), kLargeRadius, 0.5, -0.8, yaw)};
      const int w = 480, h = 320;
      const cv::Mat ids = render_id_buffer(scene, w, h);
      int x1 = w, y1 = h, x2 = -1, y2 = -1;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (ids.at<int32_t>(y, x) == 0) {
            x1 = std::min(x1, x);
            y1 = std::min(y1, y);
            x2 = std::max(x2, x);
            y2 = std::max(y2, y);
          }
      ASSERT_GE(x2, 0) << shape_name(static_cast<Shape>(s));
      const Box b = project_box(scene.objects[0], scene_camera(scene, w, h));
      // Pixel centres inside the silhouette lie inside the box; the box's edges are within a
      // pixel of the outermost covered pixel centres.
      const std::string what =
          std::string(shape_name(static_cast<Shape>(s))) + " yaw " + std::to_string(yaw);
      EXPECT_LE(b.x1, x1 + 0.5) << what;
      EXPECT_LE(b.y1, y1 + 0.5) << what;
      EXPECT_GE(b.x2, x2 + 0.5) << what;
      EXPECT_GE(b.y2, y2 + 0.5) << what;
      EXPECT_GT(b.x1, x1 - 0.5) << what;
      EXPECT_GT(b.y1, y1 - 0.5) << what;
      EXPECT_LT(b.x2, x2 + 1.5) << what;
      EXPECT_LT(b.y2, y2 + 1.5) << what;
    }
  }
}

TEST(Boxes, ClipToTheImage) {
  const Box b = clip_box({-5, 10, 500, 330}, 480, 320);
  EXPECT_EQ(b.x1, 0);
  EXPECT_EQ(b.y1, 10);
  EXPECT_EQ(b.x2, 480);
  EXPECT_EQ(b.y2, 320);
}

// ---- rendering ------------------------------------------------------------------------------

RenderOptions small_image() {
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  return opt;
}

std::vector<uchar> png_bytes(const cv::Mat& image) {
  std::vector<uchar> buf;
  cv::imencode(".png", image, buf, {cv::IMWRITE_PNG_COMPRESSION, 6});
  return buf;
}

TEST(Render, IsDeterministicAndSeedDependent) {
  const SplitSpec spec = split_spec("mixed");
  auto make = [&](uint64_t seed, int threads) {
    Rng rng(seed);
    const SampledScene scene = sample_scene(spec, rng);
    RenderOptions opt = small_image();
    opt.threads = threads;
    return std::make_pair(png_bytes(render_scene(scene, opt)),
                          scene_to_json(scene, "train", 0, "x.png", opt.width, opt.height).dump());
  };
  const auto a = make(42, 1), b = make(42, 1), c = make(43, 1), d = make(42, 3);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_EQ(a.first, d.first) << "the image depends on the thread count";
  EXPECT_NE(a.first, c.first);
  EXPECT_NE(a.second, c.second);
}

TEST(Render, SameSceneAtAnySize) {
  // The visibility check runs at 480x320 whatever the output size, so a seed gives one scene.
  Rng a(9), b(9);
  const SampledScene s1 = sample_scene(split_spec("standard"), a);
  const SampledScene s2 = sample_scene(split_spec("standard"), b);
  EXPECT_EQ(scene_to_json(s1, "t", 0, "x", 480, 320).at("objects").size(),
            scene_to_json(s2, "t", 0, "x", 160, 120).at("objects").size());
  EXPECT_EQ(s1.objects[0].position, s2.objects[0].position);
}

TEST(Render, ObjectsDifferFromBareGround) {
  Rng rng(5);
  const SampledScene scene = sample_scene(split_spec("standard"), rng);
  SampledScene bare = scene;
  bare.objects.clear();
  const RenderOptions opt = small_image();
  const cv::Mat with = render_scene(scene, opt), without = render_scene(bare, opt);
  ASSERT_EQ(with.type(), CV_8UC3);
  ASSERT_EQ(with.size(), cv::Size(160, 120));
  const Camera cam = scene_camera(scene, opt.width, opt.height);
  const cv::Mat ids = render_id_buffer(scene, opt.width, opt.height);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Box b = clip_box(project_box(scene.objects[i], cam), opt.width, opt.height);
    const cv::Rect roi(
        cv::Point(static_cast<int>(b.x1), static_cast<int>(b.y1)),
        cv::Point(static_cast<int>(std::ceil(b.x2)), static_cast<int>(std::ceil(b.y2))));
    cv::Mat diff;
    cv::absdiff(with(roi), without(roi), diff);
    const cv::Scalar mean = cv::mean(diff);
    EXPECT_GT(mean[0] + mean[1] + mean[2], 15.0) << "object " << i;
    // The bare ground has no object pixels at all.
    EXPECT_GT(cv::countNonZero(ids == static_cast<int>(i)), 0);
  }
  // Far from the objects (top rows) the two renders agree within shadow noise.
  cv::Mat top_diff;
  cv::absdiff(with.rowRange(0, 5), without.rowRange(0, 5), top_diff);
  double max_diff;
  cv::minMaxLoc(top_diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 3.0);
}

double max_luma(const cv::Mat& image, const Box& box) {
  double best = 0;
  for (int y = static_cast<int>(box.y1); y < static_cast<int>(box.y2); ++y)
    for (int x = static_cast<int>(box.x1); x < static_cast<int>(box.x2); ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      best = std::max(best, 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]);
    }
  return best;
}

TEST(Render, MetalHasBrighterHighlightsThanRubber) {
  for (const char* color : {"red", "blue", "green"}) {
    SampledScene scene;
    scene.camera_center = kBaseCameraCenter;
    scene.lamp_positions = base_lamp_positions();
    SampledObject sphere = clevr_object(Shape::sphere, kLargeRadius, 0, 0, 0);
    sphere.color = color;
    sphere.srgb = find_color(color)->srgb;
    scene.objects = {sphere};
    const RenderOptions opt = small_image();
    const Box box = clip_box(project_box(sphere, scene_camera(scene, opt.width, opt.height)),
                             opt.width, opt.height);
    scene.objects[0].material = Material::rubber;
    const double rubber = max_luma(render_scene(scene, opt), box);
    scene.objects[0].material = Material::metal;
    const double metal = max_luma(render_scene(scene, opt), box);
    EXPECT_GT(metal, rubber + 60) << color;
    EXPECT_GT(metal, 200) << color;  // a lamp's mirror image is near white
  }
}

TEST(Render, GroundLooksLikeClevr) {
  // The bare ground of the real renders: about 105 at the top, brighter towards the bottom
  // right (the key lamp), never white.
  SampledScene bare;
  bare.camera_center = kBaseCameraCenter;
  bare.lamp_positions = base_lamp_positions();
  RenderOptions opt;
  opt.supersample = 1;
  const cv::Mat img = render_scene(bare, opt);
  auto luma = [&](int x, int y) {
    const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
    return (p[0] + p[1] + p[2]) / 3.0;
  };
  EXPECT_NEAR(luma(240, 5), 104, 6);
  EXPECT_NEAR(luma(350, 310), 147, 8);
  EXPECT_GT(luma(350, 310), luma(240, 5) + 25);
}

TEST(SceneJson, HasClevrFieldsAndBoxes) {
  Rng rng(2);
  const SampledScene scene = sample_scene(split_spec("novel"), rng);
  const nlohmann::json j = scene_to_json(scene, "val", 7, "novel_000007.png", 480, 320);
  EXPECT_EQ(j.at("split"), "val");
  EXPECT_EQ(j.at("image_index"), 7);
  EXPECT_EQ(j.at("image_filename"), "novel_000007.png");
  EXPECT_EQ(j.at("image_size").at("width"), 480);
  ASSERT_EQ(j.at("objects").size(), scene.objects.size());
  for (const auto& o : j.at("objects")) {
    for (const char* key :
         {"shape", "size", "color", "material", "3d_coords", "pixel_coords", "rotation", "bbox"})
      EXPECT_TRUE(o.contains(key)) << key;
    EXPECT_TRUE(o.at("pixel_coords")[0].is_number_integer());
    const auto& b = o.at("bbox");
    EXPECT_LT(b[0].get<double>(), b[2].get<double>());
    EXPECT_GE(b[0].get<double>(), 0.0);
    EXPECT_LE(b[3].get<double>(), 320.0);
  }
  for (const char* rel : {"left", "right", "front", "behind"})
    EXPECT_EQ(j.at("relationships").at(rel).size(), scene.objects.size()) << rel;
  EXPECT_EQ(j.at("directions").size(), 6u);
  const nlohmann::json file = scene_file_json({j}, "val", "novel", 480, 320);
  EXPECT_EQ(file.at("schema"), "novel");
  EXPECT_EQ(file.at("info").at("version"), "1.0");
  EXPECT_EQ(file.at("scenes").size(), 1u);
}

}  // namespace
}  // namespace curio::render
