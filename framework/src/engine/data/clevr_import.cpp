// SPDX-License-Identifier: MIT
// Real CLEVR import (curio/engine/data/clevr_import.hpp).
#include <curio/engine/data/clevr_import.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <curio/eigen.hpp>  // first, in a block of its own: the GCC 12 AVX-512 workaround

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/render/render.hpp>
#include <curio/vision/image_file.hpp>

#include "core/json_util.hpp"

namespace curio {
namespace fs = std::filesystem;
namespace {

constexpr double kDepthWeight = 100.0;  // pz is unrounded, px/py are rounded to integers
// Bounds of a believable scene: CLEVR places objects within +-3 of the origin, and its
// rounded pixel_coords leave sub-pixel residuals (the 30 renders in data/clevr-real fit
// with at most 0.67 px). Beyond these the input is not a CLEVR scene.
constexpr double kMaxCoordinate = 100.0;
constexpr double kMaxFitResidualPx = 5.0;

Eigen::VectorXd residuals(const std::vector<ClevrObjectGeometry>& objects, const Eigen::Vector3d& c,
                          int width, int height) {
  const render::Camera cam = render::look_at_camera({c.x(), c.y(), c.z()}, width, height);
  Eigen::VectorXd r(3 * objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    const render::Point3 p = cam.project(objects[i].position);
    r(3 * i) = objects[i].pixel[0] - p[0];
    r(3 * i + 1) = objects[i].pixel[1] - p[1];
    r(3 * i + 2) = kDepthWeight * (objects[i].pixel[2] - p[2]);
  }
  return r;
}

render::Shape shape_of(const std::string& name) {
  render::Shape s;
  if (!render::parse_shape(name, &s)) throw Error("unknown CLEVR shape '" + name + "'");
  return s;
}

}  // namespace

CameraFit fit_clevr_camera(const std::vector<ClevrObjectGeometry>& objects, int width, int height) {
  if (objects.empty()) throw Error("cannot fit a camera to a scene without objects");
  Eigen::Vector3d c(render::kBaseCameraCenter[0], render::kBaseCameraCenter[1],
                    render::kBaseCameraCenter[2]);
  double lambda = 1e-3;
  Eigen::VectorXd r = residuals(objects, c, width, height);
  CameraFit fit;
  for (int it = 0; it < 50; ++it) {
    fit.iterations = it + 1;
    Eigen::MatrixXd J(r.size(), 3);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(k) = 1e-6;
      J.col(k) =
          (residuals(objects, c + d, width, height) - residuals(objects, c - d, width, height)) /
          2e-6;
    }
    const Eigen::Matrix3d JtJ = J.transpose() * J;
    const Eigen::Vector3d g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix3d A = JtJ;
      A.diagonal() *= 1.0 + lambda;
      const Eigen::Vector3d step = A.ldlt().solve(-g);
      const Eigen::VectorXd r_new = residuals(objects, c + step, width, height);
      if (r_new.squaredNorm() < r.squaredNorm()) {
        c += step;
        r = r_new;
        lambda = std::max(1e-9, lambda * 0.3);
        improved = true;
        if (step.norm() < 1e-9) it = 50;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  double ss = 0.0;
  for (size_t i = 0; i < objects.size(); ++i) {
    const double e = std::hypot(r(3 * i), r(3 * i + 1));
    ss += e * e;
    fit.max_px = std::max(fit.max_px, e);
  }
  fit.rms_px = std::sqrt(ss / objects.size());
  fit.center = {c.x(), c.y(), c.z()};
  return fit;
}

std::array<double, 4> clevr_object_box(const ClevrObjectGeometry& o, const CameraFit& fit,
                                       int width, int height) {
  render::SampledObject s;
  s.shape = shape_of(o.shape);
  s.radius = o.position[2];
  s.position = o.position;
  s.rotation = o.rotation;
  const render::Camera cam = render::look_at_camera(fit.center, width, height);
  const Box b =
      render::clip_box(render::project_box(s, cam, render::BoxModel::rendered), width, height);
  return {b.x1, b.y1, b.x2, b.y2};
}

namespace {

constexpr int kClevrWidth = 480, kClevrHeight = 320;  // CLEVR v1.0's render size

// The scene's image: present, readable, and of CLEVR v1.0's size (its boxes are computed
// through CLEVR's camera at that size).
fs::path checked_clevr_image(const nlohmann::json& scene, const std::string& where,
                             const std::string& images_dir) {
  const std::string image = scene["image_filename"].get<std::string>();
  const fs::path src = fs::path(images_dir) / image;
  if (!fs::exists(src)) throw ConfigError(where + ": image '" + src.string() + "' not found");
  ImageFileSize size;
  try {
    size = verify_image_file(src.string());
  } catch (const Error& e) {
    throw ConfigError(where + ".image_filename: " + e.what());
  }
  if (size.width != kClevrWidth || size.height != kClevrHeight)
    throw ConfigError(where + ".image_filename: '" + src.string() + "' is " +
                      std::to_string(size.width) + " x " + std::to_string(size.height) +
                      " pixels; CLEVR v1.0 renders are " + std::to_string(kClevrWidth) + " x " +
                      std::to_string(kClevrHeight));
  return src;
}

// One object's shape, position, pixel coordinates and rotation, refused when they are
// not a believable CLEVR object's.
ClevrObjectGeometry object_geometry(const nlohmann::json& o, const std::string& at) {
  ClevrObjectGeometry g;
  try {
    g.shape = o.at("shape").get<std::string>();
    const auto p = o.at("3d_coords").get<std::vector<double>>();
    const auto px = o.at("pixel_coords").get<std::vector<double>>();
    if (p.size() != 3 || px.size() != 3) throw std::runtime_error("need 3 numbers");
    g.position = {p[0], p[1], p[2]};
    g.pixel = {px[0], px[1], px[2]};
    g.rotation = o.at("rotation").get<double>();
    shape_of(g.shape);
  } catch (const std::exception& e) {
    throw ConfigError(at +
                      ": expected shape, 3d_coords [x,y,z], pixel_coords [px,py,pz] "
                      "and rotation (" +
                      e.what() + ")");
  }
  for (double v : g.position)
    if (!(std::abs(v) <= kMaxCoordinate))
      throw ConfigError(at + ".3d_coords: expected numbers within +-" +
                        std::to_string(static_cast<int>(kMaxCoordinate)) +
                        " scene units (CLEVR's lie within +-4)");
  if (!(g.position[2] > 0))
    throw ConfigError(at + ".3d_coords: z is the object's half-size and must be > 0");
  for (double v : g.pixel)
    if (!std::isfinite(v)) throw ConfigError(at + ".pixel_coords: expected finite numbers");
  if (!std::isfinite(g.rotation)) throw ConfigError(at + ".rotation: expected a finite number");
  return g;
}

// The camera that best explains the objects' pixel coordinates; a poor fit means the
// scene's 3d_coords and pixel_coords do not belong together.
CameraFit fitted_camera(const std::vector<ClevrObjectGeometry>& geometry,
                        const std::string& where) {
  const CameraFit fit = fit_clevr_camera(geometry, kClevrWidth, kClevrHeight);
  if (!(fit.max_px <= kMaxFitResidualPx))
    throw ConfigError(where + ": the camera fitted to its pixel_coords misses an object by " +
                      format_fixed(fit.max_px, 2) + " px (at most " +
                      format_fixed(kMaxFitResidualPx, 2) +
                      " is accepted): its 3d_coords and pixel_coords disagree");
  return fit;
}

// Completes scenes[i] in place (every object's bbox, the image size, the fitted camera)
// and copies its image into images/. Returns the camera fit, for the summary.
CameraFit import_scene(nlohmann::json& scene, const std::string& where,
                       const std::string& images_dir, const fs::path& tmp) {
  if (!scene.is_object() || !scene.contains("objects") || !scene["objects"].is_array() ||
      !scene.contains("image_filename") || !scene["image_filename"].is_string())
    throw ConfigError(where + ": expected \"image_filename\" and an \"objects\" list");
  const fs::path src = checked_clevr_image(scene, where, images_dir);
  std::vector<ClevrObjectGeometry> geometry;
  for (size_t k = 0; k < scene["objects"].size(); ++k)
    geometry.push_back(
        object_geometry(scene["objects"][k], where + ".objects[" + std::to_string(k) + "]"));
  if (geometry.empty()) throw ConfigError(where + ": a scene needs at least one object");
  const CameraFit fit = fitted_camera(geometry, where);
  for (size_t k = 0; k < geometry.size(); ++k) {
    const auto b = clevr_object_box(geometry[k], fit, kClevrWidth, kClevrHeight);
    if (!(b[0] < b[2] && b[1] < b[3]))
      throw ConfigError(where + ".objects[" + std::to_string(k) +
                        "]: its box is empty: the object lies outside the image");
    scene["objects"][k]["bbox"] = {b[0], b[1], b[2], b[3]};
  }
  scene["image_size"] = {{"width", kClevrWidth}, {"height", kClevrHeight}};
  scene["camera_center"] = {fit.center[0], fit.center[1], fit.center[2]};
  fs::copy_file(src, tmp / "images" / scene["image_filename"].get<std::string>());
  return fit;
}

}  // namespace

ClevrImportSummary import_clevr(const std::string& scenes_json, const std::string& images_dir,
                                const std::string& out_dir, bool force) {
  const std::string bytes = read_file(scenes_json);
  nlohmann::json file = json_util::parse(bytes, scenes_json);
  const std::string name = fs::path(scenes_json).filename().string();
  if (!file.is_object() || !file.contains("scenes") || !file["scenes"].is_array())
    throw ConfigError(name + ": expected an object with a \"scenes\" list (a CLEVR scene file)");
  // Everything the scene reader checks (CLEVR's vocabulary, relationship indices, unique
  // image names and indices, finite numbers), before any file is written.
  parse_scene_json(bytes, scenes_json, load_schema("clevr"));
  StagingDirectory staging(out_dir, "dataset", force);
  const fs::path tmp(staging.path());
  fs::create_directories(tmp / "images");
  ClevrImportSummary summary;
  std::vector<double> rms;
  for (size_t i = 0; i < file["scenes"].size(); ++i) {
    nlohmann::json& scene = file["scenes"][i];
    const CameraFit fit =
        import_scene(scene, name + ": scenes[" + std::to_string(i) + "]", images_dir, tmp);
    rms.push_back(fit.rms_px);
    summary.max_px = std::max(summary.max_px, fit.max_px);
    ++summary.scenes;
    summary.objects += static_cast<int>(scene["objects"].size());
  }
  file["schema"] = "clevr";
  write_file_atomic((tmp / "scenes.json").string(), file.dump(1) + "\n");
  staging.commit();
  std::sort(rms.begin(), rms.end());
  summary.median_rms_px = rms.empty() ? 0.0 : rms[rms.size() / 2];
  return summary;
}

}  // namespace curio
