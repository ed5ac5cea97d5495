// SPDX-License-Identifier: MIT
// Unit under test: the learned extractor (curio/vision/cnn_extractor.hpp) on the shipped
// generic networks, and the square box crops it reads (curio/vision/box_crops.hpp).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include <curio/errors.hpp>
#include <curio/vision/box_crops.hpp>
#include <curio/vision/cnn_extractor.hpp>

namespace {

namespace fs = std::filesystem;
using curio::Box;
using curio::vision::PixelImage;

const fs::path kModels = fs::path(CURIO_TEST_SOURCE_DIR) / "experiments" / "models";

/// A grey image with one coloured rectangle.
PixelImage picture(uint8_t r, uint8_t g, uint8_t b) {
  PixelImage im = PixelImage::filled(120, 80, 128, 128, 128);
  for (int y = 20; y < 50; ++y)
    for (int x = 30; x < 70; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = b, p[1] = g, p[2] = r;
    }
  return im;
}

TEST(SquareBoxCrop, KeepsProportionsAndRepeatsTheBorder) {
  const PixelImage im = picture(255, 0, 0);
  // The box is the red rectangle (40 x 30): its enclosing square is 40 x 40, so the top and
  // bottom 5 rows of the crop are the grey around it, and the middle is red.
  const auto crop = curio::vision::square_box_crop(im, Box{30, 20, 70, 50}, 8);
  ASSERT_EQ(crop.size(), 8u * 8 * 3);
  auto at = [&](int x, int y, int c) { return crop[3 * (8 * y + x) + c]; };
  EXPECT_EQ(at(4, 4, 0), 255);  // red, in RGB order
  EXPECT_EQ(at(4, 4, 2), 0);
  EXPECT_EQ(at(4, 0, 0), 128);  // grey above
  // A box at the image's corner: the square leaves the image, the border pixel repeats.
  const auto corner = curio::vision::square_box_crop(im, Box{0, 0, 10, 4}, 8);
  EXPECT_EQ(corner[0], 128);
  EXPECT_THROW(curio::vision::square_box_crop(im, Box{0, 0, 10, 4}, 0), curio::Error);
}

TEST(CnnExtractor, ShippedNetworksLoadWithTheirWidth) {
  for (int width : {4, 8, 16, 32, 64, 80, 96, 128, 256}) {
    const fs::path model = kModels / ("cnn_w" + std::to_string(width) + ".onnx");
    ASSERT_TRUE(fs::exists(model)) << model;
    const auto ex = curio::vision::make_cnn_extractor(model.string(), 32);
    EXPECT_EQ(ex->dimension(), width);
    EXPECT_EQ(ex->name(), "cnn");
    EXPECT_EQ(ex->feature_names().size(), static_cast<size_t>(width));
  }
}

TEST(CnnExtractor, FeaturesAreDeterministicPerBoxAndSeeColour) {
  const auto ex = curio::vision::make_cnn_extractor((kModels / "cnn_w16.onnx").string(), 32);
  const std::vector<Box> boxes{{30, 20, 70, 50}, {0, 0, 30, 30}};
  const auto red = ex->extract(picture(220, 30, 30), boxes);
  ASSERT_EQ(red.rows(), 2);
  ASSERT_EQ(red.cols(), 16);
  EXPECT_EQ(red, ex->extract(picture(220, 30, 30), boxes));  // bit for bit
  const auto blue = ex->extract(picture(30, 30, 220), boxes);
  EXPECT_GT((red.row(0) - blue.row(0)).norm(), 1e-3) << "the network must see colour";
  // One box alone gives its row of the batch: boxes do not influence each other.
  const auto alone = ex->extract(picture(220, 30, 30), {boxes[0]});
  EXPECT_LT((alone.row(0) - red.row(0)).cwiseAbs().maxCoeff(), 1e-5);
  // Threads have their own network: the same numbers from two at once.
  curio::vision::FeatureMatrix a, b;
  std::thread t1([&] { a = ex->extract(picture(220, 30, 30), boxes); });
  std::thread t2([&] { b = ex->extract(picture(220, 30, 30), boxes); });
  t1.join();
  t2.join();
  EXPECT_EQ(a, red);
  EXPECT_EQ(b, red);
  EXPECT_EQ(ex->extract(picture(1, 2, 3), {}).rows(), 0);
}

TEST(CnnExtractor, BadFilesAreConfigErrorsNamingThem) {
  const fs::path dir = fs::temp_directory_path() / ("curio_cnn_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "junk.onnx") << "not a network";
  for (const fs::path& p : {dir / "missing.onnx", dir, dir / "junk.onnx"}) {
    try {
      curio::vision::make_cnn_extractor(p.string(), 32);
      ADD_FAILURE() << p << " was accepted";
    } catch (const curio::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(curio::vision::make_cnn_extractor((kModels / "cnn_w16.onnx").string(), 4),
               curio::ConfigError);
  fs::remove_all(dir);
}

}  // namespace
