// SPDX-License-Identifier: MIT
// Unit under test: the frozen feature extractors (curio/vision/features.hpp), their dataset
// cache, and the FeatureVisualSystem that the vision plug-ins are made of.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/data/dataset.hpp>
#include <curio/engine/data/generate.hpp>
#include <curio/errors.hpp>
#include <curio/render/render.hpp>
#include <curio/vision/feature_visual_system.hpp>
#include <curio/vision/features.hpp>

namespace {

namespace fs = std::filesystem;
using curio::Box;
using curio::vision::FeatureMatrix;
using curio::vision::PixelImage;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int column(const curio::vision::FeatureExtractor& e, const std::string& name) {
  const auto names = e.feature_names();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  ADD_FAILURE() << "no feature named " << name;
  return 0;
}

/// A render of one object alone on the floor (curio's renderer, CLEVR's base camera).
struct SingleRender {
  PixelImage image;
  Box box;
};
SingleRender render_single(curio::render::Shape shape, const std::string& colour,
                           curio::render::Material material, int width = 240, int height = 160) {
  namespace r = curio::render;
  r::SampledScene scene;
  scene.camera_center = r::kBaseCameraCenter;
  scene.lamp_positions = r::base_lamp_positions();
  r::SampledObject o;
  o.shape = shape;
  o.color = colour;
  o.srgb = r::find_color(colour)->srgb;
  o.material = material;
  o.size = "large";
  o.radius = r::kLargeRadius;
  o.position = {0.5, -0.5, r::kLargeRadius};
  o.rotation = 0.6;
  scene.objects.push_back(o);
  r::RenderOptions ro;
  ro.width = width;
  ro.height = height;
  const cv::Mat m = r::render_scene(scene, ro);
  SingleRender out;
  out.image.width = m.cols;
  out.image.height = m.rows;
  out.image.bgr.assign(m.data, m.data + static_cast<size_t>(m.cols) * m.rows * 3);
  out.box = r::clip_box(r::project_box(o, r::scene_camera(scene, width, height)), width, height);
  return out;
}

/// Paints a filled disc (red, green, blue) with a soft vertical shading ramp.
void paint_disc(PixelImage& im, double cx, double cy, double radius, int red, int green, int blue,
                double shade) {
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      if (dx * dx + dy * dy > radius * radius) continue;
      const double s = shade * (1.0 - 0.3 * (dy / radius + 1.0) / 2.0);
      uint8_t* p = im.pixel(x, y);
      p[0] = static_cast<uint8_t>(std::clamp(blue * s, 0.0, 255.0));
      p[1] = static_cast<uint8_t>(std::clamp(green * s, 0.0, 255.0));
      p[2] = static_cast<uint8_t>(std::clamp(red * s, 0.0, 255.0));
    }
}

/// A small rendered dataset shared by the tests of this file (rendered once per process).
class RenderedDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ =
        fs::temp_directory_path() / ("curio_vision_features_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    curio::GenerateSpec spec;
    spec.split = "standard";
    spec.subset = "train";
    spec.count = 6;
    spec.seed = 11;
    spec.width = 240;
    spec.height = 160;
    curio::generate_dataset(spec, (root_ / "data").string());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override { curio::vision::forget_memoized_features(); }

  static curio::Dataset load(const fs::path& dir, const std::string& name = "rendered") {
    return curio::load_dataset(dir.string(), "", name, true);
  }

  static fs::path root_;
};
fs::path RenderedDataset::root_;

TEST(VisionFeatures, NamesMatchTheDimensionAndAreUnique) {
  for (const std::string name : {"clevr", "arid"}) {
    const auto e = curio::vision::make_extractor(name);
    EXPECT_EQ(e->name(), name);
    EXPECT_FALSE(e->version().empty());
    const auto names = e->feature_names();
    EXPECT_EQ(static_cast<int>(names.size()), e->dimension()) << name;
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << name;
    EXPECT_GT(e->dimension(), 100) << name;
  }
  EXPECT_THROW(curio::vision::make_extractor("sift"), curio::ConfigError);
}

TEST(VisionFeatures, OddBoxesGiveFiniteFeatures) {
  PixelImage im = PixelImage::filled(120, 80, 120, 120, 120);
  paint_disc(im, 30, 40, 12, 200, 30, 30, 1.0);
  const std::vector<Box> boxes{{18, 28, 42, 52},           // an ordinary box
                               {50, 50, 50, 50},           // empty
                               {-20, -10, 5, 6},           // mostly outside, top-left
                               {110, 70, 400, 300},        // mostly outside, bottom-right
                               {0, 0, 120, 80},            // the whole image
                               {60.2, 10.3, 60.9, 10.8}};  // less than a pixel
  for (const std::string name : {"clevr", "arid"}) {
    const auto e = curio::vision::make_extractor(name);
    const FeatureMatrix f = e->extract(im, boxes);
    ASSERT_EQ(f.rows(), static_cast<int>(boxes.size()));
    ASSERT_EQ(f.cols(), e->dimension());
    EXPECT_TRUE(f.allFinite()) << name;
    EXPECT_LT(f.cwiseAbs().maxCoeff(), 50.0f) << name << ": features should be of order one";
    EXPECT_EQ(e->extract(im, {}).rows(), 0);
  }
}

TEST(VisionFeatures, RedAndBlueObjectsSeparateInColourFeatures) {
  // Six red and six blue discs of different shades and sizes on a grey floor.
  PixelImage im = PixelImage::filled(360, 120, 118, 118, 120);
  std::vector<Box> boxes;
  std::vector<int> is_red;
  for (int i = 0; i < 12; ++i) {
    const double cx = 30 + 55 * (i % 6), cy = i < 6 ? 32 : 88, r = 12 + 3 * (i % 4);
    const double shade = 0.55 + 0.09 * (i % 5);
    const bool red = (i + i / 6) % 2 == 0;
    if (red)
      paint_disc(im, cx, cy, r, 173, 35, 35, shade * 1.3);
    else
      paint_disc(im, cx, cy, r, 42, 75, 215, shade * 1.2);
    boxes.push_back({cx - r, cy - r, cx + r, cy + r});
    is_red.push_back(red);
  }
  const auto e = curio::vision::make_clevr_extractor();
  const FeatureMatrix f = e->extract(im, boxes);
  const int a = column(*e, "color.dominant_a"), b = column(*e, "color.dominant_b");
  // CIE a* is red-green, b* yellow-blue: red has a* >> 0, blue b* << 0, on every shade.
  for (int i = 0; i < 12; ++i) {
    if (is_red[i]) {
      EXPECT_GT(f(i, a), 1.0f) << i;
    } else {
      EXPECT_LT(f(i, b), -1.0f) << i;
    }
  }
  // Nearest class centroid over the whole colour group (trained on the top row, tested on the
  // bottom row) separates them with a wide margin.
  std::vector<int> colour_cols;
  const auto names = e->feature_names();
  for (size_t j = 0; j < names.size(); ++j)
    if (names[j].rfind("color.", 0) == 0) colour_cols.push_back(static_cast<int>(j));
  Eigen::VectorXf centroid[2] = {Eigen::VectorXf::Zero(colour_cols.size()),
                                 Eigen::VectorXf::Zero(colour_cols.size())};
  int count[2] = {0, 0};
  auto colour_row = [&](int i) {
    Eigen::VectorXf v(colour_cols.size());
    for (size_t j = 0; j < colour_cols.size(); ++j) v[j] = f(i, colour_cols[j]);
    return v;
  };
  for (int i = 0; i < 6; ++i) {
    centroid[is_red[i]] += colour_row(i);
    ++count[is_red[i]];
  }
  ASSERT_GT(count[0], 0);
  ASSERT_GT(count[1], 0);
  for (int c = 0; c < 2; ++c) centroid[c] /= static_cast<float>(count[c]);
  for (int i = 6; i < 12; ++i) {
    const float own = (colour_row(i) - centroid[is_red[i]]).norm();
    const float other = (colour_row(i) - centroid[1 - is_red[i]]).norm();
    EXPECT_LT(2.0f * own, other) << "disc " << i;
  }
}

TEST(VisionFeatures, AHiddenObjectKeepsItsOwnColour) {
  // A red disc behind a larger blue disc that covers its centre: the blue disc's box bottom
  // is lower, so it is nearer. The red object's colour must come from its visible rim, not
  // from the blue pixels in the middle of its box.
  PixelImage im = PixelImage::filled(200, 140, 118, 118, 120);
  paint_disc(im, 90, 60, 22, 173, 35, 35, 1.2);   // far, red: box (68, 38)-(112, 82)
  paint_disc(im, 100, 75, 26, 42, 75, 215, 1.1);  // near, blue: box (74, 49)-(126, 101)
  const std::vector<Box> boxes{{68, 38, 112, 82}, {74, 49, 126, 101}};
  const auto e = curio::vision::make_clevr_extractor();
  const FeatureMatrix f = e->extract(im, boxes);
  const int a = column(*e, "color.dominant_a"), b = column(*e, "color.dominant_b");
  EXPECT_GT(f(0, a), 1.0f) << "the hidden red object reads as red";
  EXPECT_GT(f(0, b), 0.0f) << "and not as blue";
  EXPECT_LT(f(1, b), -1.0f) << "the blue one in front is blue";
  // Listing the boxes the other way round changes nothing: nearness comes from the boxes.
  const FeatureMatrix g = e->extract(im, {boxes[1], boxes[0]});
  EXPECT_TRUE(g.row(0) == f.row(1));
  EXPECT_TRUE(g.row(1) == f.row(0));
}

TEST(VisionFeatures, MetalAndRubberRendersDifferInHighlightFeatures) {
  namespace r = curio::render;
  const auto e = curio::vision::make_clevr_extractor();
  const int spread = column(*e, "material.L_std");
  const int dark = column(*e, "material.L_q02");
  const int bright = column(*e, "material.bright_share");
  const int grad = column(*e, "material.gradient_mean");
  for (const auto shape : {r::Shape::sphere, r::Shape::cube, r::Shape::cylinder})
    for (const std::string colour : {"red", "blue", "gray", "yellow"}) {
      const SingleRender rubber = render_single(shape, colour, r::Material::rubber);
      const SingleRender metal = render_single(shape, colour, r::Material::metal);
      const FeatureMatrix fr = e->extract(rubber.image, {rubber.box});
      const FeatureMatrix fm = e->extract(metal.image, {metal.box});
      const std::string what = std::string(r::shape_name(shape)) + " " + colour;
      // A mirror shows the dark sky and bright lamps where matte rubber is evenly shaded:
      // a wider lightness spread, a darker bottom end, sharper edges inside the object,
      // and highlights (never fewer than on rubber).
      EXPECT_GT(fm(0, spread), fr(0, spread) + 0.1f) << what;
      EXPECT_LT(fm(0, dark), fr(0, dark) - 0.1f) << what;
      EXPECT_GT(fm(0, grad), 1.5f * fr(0, grad)) << what;
      EXPECT_GE(fm(0, bright), fr(0, bright)) << what;
    }
}

TEST(VisionFeatures, LargerObjectsLowerInTheImageGetTheSameNormalisedSize) {
  // The same box shape, near (low in the image, big) and far (high, small) with sizes in
  // the ratio of their distance below the horizon: the perspective-normalised size agrees,
  // the raw size does not.
  const PixelImage im = PixelImage::filled(480, 320, 120, 120, 120);
  const double horizon = -0.384 * 320;
  const double near_bottom = 300, far_bottom = 120;
  const double s = (far_bottom - horizon) / (near_bottom - horizon);
  const Box near{200, near_bottom - 90, 280, near_bottom};
  const Box far{100, far_bottom - 90 * s, 100 + 80 * s, far_bottom};
  const auto e = curio::vision::make_clevr_extractor();
  const FeatureMatrix f = e->extract(im, {near, far});
  const int norm = column(*e, "geometry.log_height_over_depth");
  const int raw = column(*e, "geometry.log_height");
  EXPECT_NEAR(f(0, norm), f(1, norm), 1e-3);
  EXPECT_GT(std::abs(f(0, raw) - f(1, raw)), 0.5f);
}

TEST_F(RenderedDataset, ExtractionIsDeterministic) {
  const curio::Dataset d = load(root_ / "data");
  const auto e1 = curio::vision::make_clevr_extractor();
  const auto e2 = curio::vision::make_clevr_extractor();
  const PixelImage im = curio::vision::read_image(d.view.images[0].image_path);
  const FeatureMatrix a = e1->extract(im, d.view.images[0].boxes);
  const FeatureMatrix b = e1->extract(im, d.view.images[0].boxes);
  const FeatureMatrix c = e2->extract(im, d.view.images[0].boxes);
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a == c);
  // Whole datasets too, whatever the thread count.
  const auto f1 = curio::vision::compute_dataset_features(*e1, d.view, 1);
  const auto f3 = curio::vision::compute_dataset_features(*e1, d.view, 3);
  EXPECT_TRUE(f1.rows == f3.rows);
  EXPECT_EQ(f1.row_offset, f3.row_offset);
  EXPECT_TRUE(f1.rows.middleRows(0, a.rows()) == a);
}

TEST_F(RenderedDataset, FeaturesDependOnlyOnPixelsAndBoxes) {
  // A copy of the dataset whose scene file tells lies about every object: other labels,
  // other 3-D positions and rotations. The features must not move.
  const fs::path liar = root_ / "liar";
  fs::remove_all(liar);
  fs::create_directories(liar);
  fs::copy(root_ / "data" / "images", liar / "images", fs::copy_options::recursive);
  nlohmann::json scenes = nlohmann::json::parse(slurp(root_ / "data" / "scenes.json"));
  for (auto& s : scenes["scenes"])
    for (auto& o : s["objects"]) {
      o["color"] = o["color"] == "red" ? "blue" : "red";
      o["material"] = o["material"] == "metal" ? "rubber" : "metal";
      o["shape"] = o["shape"] == "cube" ? "sphere" : "cube";
      o["size"] = o["size"] == "large" ? "small" : "large";
      o["3d_coords"] = {0.0, 0.0, 0.0};
      o["rotation"] = 0.0;
    }
  std::ofstream(liar / "scenes.json") << scenes.dump();

  const curio::Dataset truth = load(root_ / "data", "same");
  const curio::Dataset lies = load(liar, "same");
  ASSERT_NE(truth.scenes[0].objects[0].states, lies.scenes[0].objects[0].states);
  for (const std::string name : {"clevr", "arid"}) {
    const auto e = curio::vision::make_extractor(name);
    const auto a = curio::vision::compute_dataset_features(*e, truth.view, 2);
    const auto b = curio::vision::compute_dataset_features(*e, lies.view, 2);
    EXPECT_TRUE(a.rows == b.rows) << name;
  }
  // The pixels do matter: a changed image changes its features.
  const auto e = curio::vision::make_clevr_extractor();
  PixelImage im = curio::vision::read_image(truth.view.images[0].image_path);
  const FeatureMatrix before = e->extract(im, truth.view.images[0].boxes);
  for (size_t i = 0; i < im.bgr.size(); i += 3) std::swap(im.bgr[i], im.bgr[i + 2]);
  EXPECT_FALSE(before == e->extract(im, truth.view.images[0].boxes));
}

TEST_F(RenderedDataset, CacheWritesOnceAndReloadsIdenticalValues) {
  const curio::Dataset d = load(root_ / "data");
  const auto e = curio::vision::make_clevr_extractor();
  curio::vision::FeatureOptions o;
  o.cache_dir = (root_ / "cache").string();
  std::vector<std::string> messages;
  o.log = [&](int, const std::string& m) { messages.push_back(m); };
  const std::string path = curio::vision::feature_cache_path(o.cache_dir, *e, d.view);
  fs::remove(path);

  const auto first = curio::vision::dataset_features(*e, d.view, o);
  ASSERT_TRUE(fs::exists(path));
  const auto written = fs::last_write_time(path);
  EXPECT_EQ(first->num_images(), d.size());
  // The same process gets the same object back without touching the disk.
  EXPECT_EQ(curio::vision::dataset_features(*e, d.view, o).get(), first.get());

  // A later run (memory forgotten) reads the file: identical values, file not rewritten.
  curio::vision::forget_memoized_features();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  messages.clear();
  const auto second = curio::vision::dataset_features(*e, d.view, o);
  EXPECT_NE(second.get(), first.get());
  EXPECT_TRUE(second->rows == first->rows);
  EXPECT_EQ(second->row_offset, first->row_offset);
  EXPECT_EQ(fs::last_write_time(path), written);
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().find("loaded"), std::string::npos) << messages.front();
  // Nothing but the cache file is left in the cache directory (no temporary files).
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(o.cache_dir))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 1);

  // A damaged file is recomputed and replaced, with a warning.
  std::string bytes = slurp(path);
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  curio::vision::forget_memoized_features();
  messages.clear();
  const auto third = curio::vision::dataset_features(*e, d.view, o);
  EXPECT_TRUE(third->rows == first->rows);
  EXPECT_EQ(slurp(path), bytes);
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().find("unreadable"), std::string::npos) << messages.front();

  // Other boxes are another cache entry.
  curio::DatasetRef moved = d.view;
  moved.images[0].boxes[0].x1 += 1.0;
  EXPECT_NE(curio::vision::feature_cache_path(o.cache_dir, *e, moved), path);
}

TEST(VisionFeatures, SerializationRoundTripsAndRejectsDamage) {
  curio::vision::DatasetFeatures f;
  f.dataset_id = "x@1";
  f.extractor = "clevr";
  f.version = "9";
  f.row_offset = {0, 2, 2, 5};
  f.rows = FeatureMatrix::Random(5, 7);
  const std::string bytes = curio::vision::serialize_features(f, "k1");
  const auto g = curio::vision::deserialize_features(bytes, "k1");
  EXPECT_TRUE(g.rows == f.rows);
  EXPECT_EQ(g.row_offset, f.row_offset);
  EXPECT_EQ(g.dataset_id, f.dataset_id);
  EXPECT_EQ(g.num_boxes(1), 0);
  EXPECT_THROW(curio::vision::deserialize_features(bytes, "k2"), curio::Error);
  EXPECT_THROW(curio::vision::deserialize_features(bytes.substr(0, bytes.size() - 1), "k1"),
               curio::Error);
  EXPECT_THROW(curio::vision::deserialize_features("garbage", ""), curio::Error);
}

curio::PluginConfig vision_config(const curio::VisualSystem& vs, const std::string& cache_dir) {
  curio::PluginConfig c;
  c.plugin_name = "test_vision";
  c.cache_dir = cache_dir;
  c.seed = 5;
  for (const auto& spec : vs.param_specs()) {
    curio::ParamValue v;
    v.type = spec.type;
    v.text = spec.default_value;
    v.where = "default";
    if (spec.type == curio::ParamType::boolean) v.boolean = spec.default_value == "true";
    if (spec.type == curio::ParamType::integer) v.integer = std::stoll(spec.default_value);
    if (spec.type == curio::ParamType::number) v.number = std::stod(spec.default_value);
    c.values[spec.name] = v;
  }
  return c;
}

TEST_F(RenderedDataset, VisualSystemLearnsSavesAndRestores) {
  const curio::Dataset d = load(root_ / "data");
  curio::vision::FeatureVisualSystem vs(curio::vision::make_clevr_extractor());
  curio::PluginConfig config = vision_config(vs, "");
  config.values["hidden"].integer = 16;
  vs.configure(config, *d.schema);
  // An unprepared dataset is a clear error, not a crash.
  curio::VisualGraph out;
  EXPECT_THROW(vs.predict(d.view.images[0], out), curio::Error);
  vs.prepare(d.view);
  vs.reset(3);
  vs.predict(d.view.images[0], out);
  EXPECT_EQ(out.num_objects(), static_cast<int>(d.view.images[0].boxes.size()));
  EXPECT_EQ(out.num_concepts(), d.schema->num_concepts());

  // Train on every true label: the training objects are then mostly recognised.
  curio::TrainingRequest request;
  for (int i = 0; i < d.size(); ++i)
    for (int k = 0; k < d.scenes[i].num_objects(); ++k)
      request.examples.push_back({&d.view.images[i], k, d.scenes[i].objects[k].states});
  request.concept_active.assign(d.schema->num_concepts(), true);
  request.steps = 300;
  request.learning_rate = 3e-3;
  vs.train(request);
  int right = 0, total = 0;
  for (int i = 0; i < d.size(); ++i) {
    vs.predict(d.view.images[i], out);
    for (int k = 0; k < d.scenes[i].num_objects(); ++k)
      for (int a = 0; a < d.schema->num_concepts(); ++a) {
        right += out.argmax(k, a) == d.scenes[i].objects[k].states[a];
        ++total;
      }
  }
  EXPECT_GT(right, 0.9 * total);

  // save/load: a fresh instance predicts exactly the same.
  const std::string state = vs.save_state();
  curio::vision::FeatureVisualSystem copy(curio::vision::make_clevr_extractor());
  copy.configure(config, *d.schema);
  copy.prepare(d.view);
  copy.load_state(state);
  curio::VisualGraph a, b;
  vs.predict(d.view.images[1], a);
  copy.predict(d.view.images[1], b);
  for (int c = 0; c < d.schema->num_concepts(); ++c)
    EXPECT_TRUE(a.concept_matrix(c) == b.concept_matrix(c));
  // reset() forgets the training.
  copy.reset(3);
  copy.predict(d.view.images[1], b);
  EXPECT_FALSE(a.concept_matrix(1) == b.concept_matrix(1));

  // A state of other features is refused.
  curio::vision::FeatureVisualSystem other(curio::vision::make_arid_extractor());
  other.configure(vision_config(other, ""), *d.schema);
  EXPECT_THROW(other.load_state(state), curio::Error);
  EXPECT_THROW(other.load_state("not a state"), curio::Error);

  // Mismatched requests are errors that say what is wrong.
  curio::TrainingRequest bad = request;
  bad.examples.resize(1);
  bad.examples[0].object = 99;
  EXPECT_THROW(vs.train(bad), curio::Error);
  bad = request;
  bad.concept_active.pop_back();
  EXPECT_THROW(vs.train(bad), curio::Error);
}

}  // namespace
