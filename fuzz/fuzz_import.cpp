// SPDX-License-Identifier: MIT
// Fuzzes the dataset importers behind `curio-data import`: curio::import_clevr
// (clevr_import.hpp) and curio::import_boxes (boxes_import.hpp, with the clevr schema).
//
// Input: the JSON file, given to both. The images directory holds two real CLEVR renders
// (CLEVR_train_000005.png, CLEVR_train_000006.png) so that valid inputs get past the image
// checks; every run writes to a fresh --out and removes it after. Besides crashes and
// non-curio exceptions, a finding is an importer breaking "nothing is left behind on
// failure": after a curio::Error no scenes.json and no staging sibling may remain.
#include <memory>
#include <string>

#include <curio/core/schema_io.hpp>
#include <curio/engine/data/boxes_import.hpp>
#include <curio/engine/data/clevr_import.hpp>

#include "fuzz_util.hpp"

namespace {

namespace fz = curio::fuzz;

const fz::fs::path& images_dir() {
  static const fz::fs::path dir = [] {
    const auto d = fz::scratch_dir() / "images";
    fz::fs::create_directories(d);
    const fz::fs::path real = fz::fs::path(CURIO_SOURCE_DIR) / "data/clevr-real/images";
    for (const char* name : {"CLEVR_train_000005.png", "CLEVR_train_000006.png"})
      fz::fs::copy_file(real / name, d / name);
    return d;
  }();
  return dir;
}

// Only the directory `out` itself (absent or empty) may remain in `parent` after a failure.
bool left_nothing(const fz::fs::path& parent, const fz::fs::path& out) {
  for (const auto& e : fz::fs::directory_iterator(parent))
    if (e.path() != out || !fz::fs::is_empty(e.path())) return false;
  return true;
}

template <class F>
void run_import(const char* what, F&& import) {
  const auto parent = fz::scratch_dir() / "out";
  const auto out = parent / "dataset";
  std::error_code ec;
  fz::fs::remove_all(parent, ec);
  fz::fs::create_directories(parent);
  const bool ok = fz::expect_curio_errors(what, [&] { import(out.string()); });
  if (ok)
    fz::check(fz::fs::exists(out / "scenes.json"), "import succeeded without a scenes.json");
  else
    fz::check(left_nothing(parent, out), "a failed import left files behind");
  fz::fs::remove_all(parent, ec);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::shared_ptr<const curio::AttributeSchema> schema = curio::load_schema("clevr");
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto json = fz::scratch_dir() / "input.json";
  fz::write_file(json, input);
  const std::string images = images_dir().string();

  run_import("import_clevr",
             [&](const std::string& out) { curio::import_clevr(json.string(), images, out); });
  run_import("import_boxes", [&](const std::string& out) {
    curio::import_boxes(json.string(), images, *schema, "clevr", out);
  });
  return 0;
}
