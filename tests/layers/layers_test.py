#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""scripts/check_layers.py holds on the repository, and fails, naming the file and line,
on a copy of it with each kind of broken layer planted in (so the check cannot pass by
seeing nothing)."""
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHECK = ROOT / "scripts" / "check_layers.py"


def run_check(root):
    return subprocess.run([sys.executable, str(CHECK), "--root", str(root)],
                          capture_output=True, text=True)


class Layers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.copy = pathlib.Path(cls.tmp.name) / "repo"
        for part in ("framework", "plugins", "tests", "fuzz", "bench", "python", "examples"):
            shutil.copytree(ROOT / part, cls.copy / part,
                            ignore=shutil.ignore_patterns("build*", "__pycache__", "*.ckpt", "*.png",
                                                          "*.jpg", "*.json", "*.onnx"))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def plant(self, rel, text, append=True):
        path = self.copy / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        before = path.read_text() if path.exists() else None
        path.write_text((before or "") + text if append else text)
        self.addCleanup(lambda: path.write_text(before) if before is not None else path.unlink())

    def assert_refused(self, *needles):
        result = run_check(self.copy)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        for needle in needles:
            self.assertIn(needle, result.stderr)

    def test_the_repository_holds_its_layers(self):
        result = run_check(ROOT)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("the include graph holds its layers", result.stdout)
        self.assertEqual(run_check(self.copy).returncode, 0)

    def test_a_plugin_may_not_include_the_engine(self):
        self.plant("plugins/policies/random/random_policy.cpp",
                   "\n#include <curio/engine/rollout/rollout.hpp>\n")
        self.assert_refused("plugins/policies/random/random_policy.cpp:",
                            "'plugin' may not include 'curio/engine/rollout/rollout.hpp'")

    def test_a_tool_may_not_reach_into_a_plugin(self):
        self.plant("framework/apps/curio_run.cpp",
                   '\n#include "../../plugins/policies/random/random_policy.cpp"\n')
        self.assert_refused("framework/apps/curio_run.cpp:", "inside plugins/")

    def test_no_internal_header_in_the_public_tree(self):
        self.plant("framework/include/curio/engine/stray.hpp", "#pragma once\n", append=False)
        self.assert_refused("framework/include/curio/engine/stray.hpp: the public include tree "
                            "holds a 'engine' header")

    def test_a_public_header_may_not_include_an_internal_one(self):
        self.plant("framework/include/curio/policy.hpp", "\n#include <curio/core/composer.hpp>\n")
        self.assert_refused("framework/include/curio/policy.hpp:",
                            "'sdk' may not include 'curio/core/composer.hpp'")

    def test_an_exported_library_may_not_include_the_engine(self):
        self.plant("framework/src/vision/box_crops.cpp",
                   "\n#include <curio/engine/data/dataset.hpp>\n")
        self.assert_refused("'vision' may not include 'curio/engine/data/dataset.hpp'")

    def test_an_engine_folder_may_not_include_a_later_one(self):
        # Issue 28: the engine's folders are layers; results/ sits below run/.
        self.plant("framework/src/engine/results/summary.cpp",
                   "\n#include <curio/engine/run/evaluation.hpp>\n")
        self.assert_refused("framework/src/engine/results/summary.cpp:",
                            "the engine's 'results' may not include 'run' (it comes later in "
                            "config -> host -> files -> data -> rollout -> results -> run")

    def test_a_new_engine_folder_needs_a_place(self):
        self.plant("framework/src/engine/stray/stray.cpp",
                   "#include <curio/engine/config/experiment.hpp>\n", append=False)
        self.assert_refused("framework/src/engine/stray/stray.cpp:",
                            "the engine folder 'stray' has no place in ENGINE_ORDER")

    def test_no_include_path_into_plugins(self):
        self.plant("fuzz/CMakeLists.txt",
                   "\ntarget_include_directories(x PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policies/learned)\n")
        self.assert_refused("fuzz/CMakeLists.txt:", "an include directory inside plugins/")


if __name__ == "__main__":
    unittest.main(verbosity=2)
