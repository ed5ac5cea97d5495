// SPDX-License-Identifier: MIT
// Fuzzes the results readers curio-report uses (curio/engine/results/results.hpp):
// read_fold_curves (a fold CSV and its recognition CSV), read_complete_fold (the same,
// checked whole against a protocol's shape) and read_summary_json.
//
// Input: fold CSV, then a line "#--recognition--#", the recognition CSV, then a line
// "#--summary--#" and summary.json. Missing parts are empty files.
#include <string>

#include <curio/engine/results/fold_files.hpp>
#include <curio/engine/results/summary.hpp>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = curio::fuzz;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto first = fz::split(input, "\n#--recognition--#\n", 2);
  const auto second =
      fz::split(first.size() > 1 ? first[1] : std::string(), "\n#--summary--#\n", 2);
  const auto fold = fz::scratch_dir() / "fold_00.csv";
  const auto recognition = fz::scratch_dir() / "fold_00_recognition.csv";
  const auto summary = fz::scratch_dir() / "summary.json";
  fz::write_file(fold, first[0]);
  fz::write_file(recognition, second[0]);
  fz::write_file(summary, second.size() > 1 ? second[1] : std::string());

  fz::expect_curio_errors("read_fold_curves", [&] {
    const curio::FoldCurves f = curio::read_fold_curves(fold.string(), recognition.string());
    (void)f;
  });
  // Completeness against the shapes of tiny.yaml (3 images x rounds 0..5) and of a one-image,
  // one-round fold: a cut or reordered file must be a located error, never a summary.
  for (const curio::FoldShape shape : {curio::FoldShape{3, 5}, curio::FoldShape{1, 1}})
    fz::expect_curio_errors("read_complete_fold", [&] {
      const curio::FoldCurves f = curio::read_complete_fold(fz::scratch_dir().string(), 0, shape);
      (void)f;
    });
  fz::expect_curio_errors("read_summary_json", [&] {
    const auto entries = curio::read_summary_json(summary.string());
    (void)entries;
  });
  return 0;
}
