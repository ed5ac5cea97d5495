# SPDX-License-Identifier: MIT
"""curio as a Python module (tests/python/CMakeLists.txt runs it with the build's
PYTHONPATH): curio.Env driven by a random agent plays the episode curio-run plays for the
same seed and choices, curio.run() writes curio-run's bytes (with a Python policy running
inside this interpreter), and Results reads the summary, curves and comparisons."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import curio

SOURCE = os.environ["CURIO_TEST_SOURCE_DIR"]
BIN = os.environ["CURIO_TEST_BIN_DIR"]
POLICIES = os.path.join(SOURCE, "tests", "python", "policies")


class EnvTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="curio_env_test_")
        os.environ["CURIO_CACHE_DIR"] = os.path.join(cls.root, "cache")
        cls.file = os.path.join(cls.root, "env.yaml")
        with open(cls.file, "w", encoding="utf-8") as f:
            f.write(f"""schema_version: 1
experiment: env
seed: 11
datasets:
  tiny: {{path: {cls.root}/tiny, generate: {{split: standard, subset: test, count: 8, width: 120, height: 80}}}}
evaluate: [tiny]
protocol: {{folds: 2, images_per_fold: 4, rounds: 8, recall_at: [1, 8]}}
vision: {{type: clevr_features}}
oracle: {{type: clevr}}
output_dir: {cls.root}/out
policies:
  - {{label: NpRandom, type: python, params: {{file: {POLICIES}/np_random.py, class: NpRandom, seed: 5}}}}
  - {{label: Random, type: random}}
""")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def curio_run(self, output_dir):
        r = subprocess.run([os.path.join(BIN, "curio-run"), self.file, "--quiet",
                            "--set", f"output_dir={output_dir}"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return os.path.join(output_dir, "env")

    def test_an_env_episode_is_curio_runs_fold(self):
        sys.path.insert(0, POLICIES)
        from np_random import NpRandom

        env = curio.Env(self.file, fold=0)
        self.assertEqual(env.num_images, 4)
        self.assertEqual(env.rounds, 8)
        agent = NpRandom({"seed": 5})
        obs, info = env.reset()
        choices, rewards = [], []
        terminated = False
        while not terminated:
            k, a = obs["num_objects"], obs["num_concepts"]
            self.assertEqual(obs["beliefs"].shape[:2], (k, a))
            self.assertEqual(obs["source"].shape, (k, a))
            self.assertEqual(obs["boxes"].shape, (k, 4))
            self.assertTrue(np.allclose(obs["beliefs"].sum(axis=2), 1.0))
            action = agent.pick(k, a)
            choices.append(action)
            obs, reward, terminated, truncated, info = env.step(action)
            self.assertFalse(truncated)
            rewards.append(reward)
        env.close()

        results = curio.read_results(self.curio_run(os.path.join(self.root, "cli")))
        rows = [r for r in results.fold_rows("NpRandom", "tiny", 0) if r["played"] == "1"]
        concepts = env.concepts  # the CSV names a concept, the action indexes it
        self.assertEqual([(int(r["target"]), concepts.index(r["concept"]), int(r["reference"]))
                          for r in rows], choices)
        np.testing.assert_allclose([float(r["reward"]) for r in rows], rewards, atol=1e-6)
        np.testing.assert_allclose(results.final_recalls("NpRandom", "tiny", 0),
                                   info["final_recalls"], atol=1e-6)
        self.assertGreater(sum(rewards), 0.0)

    def test_the_results_layout_is_curio_runs(self):
        # Issue 28: the package asks the engine's layout module instead of keeping its own
        # copy of the rules (its label rule gave "" where curio-run writes "policy").
        self.assertEqual(curio.label_directory("Entropy+Context (skip_refused)"),
                         "entropy_context_skip_refused")
        self.assertEqual(curio.label_directory("+++"), "policy")
        self.assertEqual(curio._unit_directory("/r", "Ours + self", "standard", "seed_2"),
                         "/r/ours_self/standard/seed_2")
        self.assertEqual(curio._fold_file_name(3), "fold_03.csv")
        self.assertEqual(curio._fold_error_name(12), "fold_12.error")

    def test_run_reads_and_matches_curio_run(self):
        cli = self.curio_run(os.path.join(self.root, "cli2"))
        experiment = curio.load_experiment(self.file, [f"output_dir={self.root}/module"])
        self.assertEqual(experiment["policies"], ["NpRandom", "Random"])
        results = curio.run(self.file, [f"output_dir={self.root}/module"], progress=False)
        self.assertEqual(results.failed, 0)
        for policy in ("nprandom", "random"):
            for fold in (0, 1):
                name = os.path.join(policy, "tiny", f"fold_{fold:02d}.csv")
                with open(os.path.join(cli, name), "rb") as a, \
                        open(os.path.join(results.directory, name), "rb") as b:
                    self.assertEqual(a.read(), b.read(), name)
        curves = results.curves("Random", "tiny")
        self.assertEqual(curves.shape, (2, 9))
        self.assertTrue(np.all(np.diff(curves, axis=1) >= -1e-12))  # recall never drops
        self.assertEqual(results.metric("Random", "tiny", "R@8")["n"], 2)
        self.assertIsInstance(results.comparisons, list)
        # Issue 29: read back from disk, .failed is a number too, and a lookup that misses
        # names what is there.
        self.assertEqual(curio.read_results(results.directory).failed, 0)
        with self.assertRaisesRegex(KeyError, r"no policy 'Randon'.*'NpRandom', 'Random'"):
            results.metric("Randon", "tiny", "R@8")
        with self.assertRaisesRegex(KeyError, r"no split 'tiny_test'.*its splits: 'tiny'"):
            results.metric("Random", "tiny_test", "R@8")
        with self.assertRaisesRegex(KeyError, r"no metric 'R@50'.*'R@1', 'R@8'"):
            results.metric("Random", "tiny", "R@50")
        # A rerun into the same folder tells a Python caller the keyword, not the flag.
        with self.assertRaises(curio.Error) as e:
            curio.run(self.file, [f"output_dir={self.root}/module"], progress=False)
        self.assertIn("force=True", str(e.exception))
        self.assertNotIn("--force", str(e.exception))

    def test_spaces_and_action_mask_describe_each_image(self):
        # Issue 29: the spaces of the current image (K changes per image), and the mask of
        # legal (target, concept, reference) choices with reference K for none.
        env = curio.Env(self.file, fold=0)
        obs, info = env.reset()
        k, c = obs["num_objects"], obs["num_concepts"]
        self.assertTrue(info["space_changed"])
        self.assertEqual(tuple(env.action_space["nvec"]), (k, c, k + 1))
        self.assertEqual(env.observation_space["beliefs"]["shape"], obs["beliefs"].shape)
        self.assertEqual(env.observation_space["known"]["shape"], obs["known"].shape)
        mask = info["action_mask"]
        self.assertEqual(mask.shape, (k, c, k + 1))
        self.assertFalse(mask[0, 0, 0])       # about object 0 relative to itself
        self.assertTrue(mask[0, 0, k])        # zero-hop
        self.assertEqual(int(mask.sum()), k * c * k)
        # reference K (MultiDiscrete's "none") is the zero-hop question (target, concept, None).
        _, _, _, _, a = env.step(np.array([0, 0, k]))
        env.close()
        other = curio.Env(self.file, fold=0)
        other.reset()
        _, _, _, _, b = other.step((0, 0, None))
        other.close()
        self.assertEqual(a["question"], b["question"])

    def test_with_gymnasium_it_is_a_gymnasium_env(self):
        # Gymnasium is not packaged: a stand-in with its API (tests/python/fake_gymnasium).
        fake = os.path.join(SOURCE, "tests", "python", "fake_gymnasium")
        code = f"""
import curio, gymnasium
env = curio.Env({self.file!r}, fold=1)
assert isinstance(env, gymnasium.Env)
obs, info = env.reset()
k, c = obs["num_objects"], obs["num_concepts"]
assert isinstance(env.action_space, gymnasium.spaces.MultiDiscrete)
assert list(env.action_space.nvec) == [k, c, k + 1], env.action_space.nvec
assert isinstance(env.observation_space, gymnasium.spaces.Dict)
for name in ("beliefs", "entropy", "known", "source", "visual", "boxes", "num_states"):
    assert env.observation_space.spaces[name].contains(obs[name]), name
print("ok")
"""
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": fake + os.pathsep + os.environ["PYTHONPATH"]})
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_ctrl_c_stops_curio_run_and_resume_finishes_it(self):
        # Issue 30: SIGINT during curio.run stops it after the running fold (it used to run
        # on to the end); what is written is whole, and resume=True writes the rest.
        import signal
        import threading
        slow = ["policies=[{label: Slow, type: python, params: {file: " +
                os.path.join(POLICIES, "slow.py") + ", class: Slow}}]",
                "protocol.folds=4", "protocol.images_per_fold=2"]
        out = os.path.join(self.root, "interrupted")
        timer = threading.Timer(0.8, lambda: os.kill(os.getpid(), signal.SIGINT))
        timer.start()
        try:
            with self.assertRaisesRegex(KeyboardInterrupt, r"resume=True"):
                curio.run(self.file, slow + [f"output_dir={out}"], threads=1, progress=False)
        finally:
            timer.cancel()
        folder = os.path.join(out, "env", "slow", "tiny")
        written = [f for f in os.listdir(folder) if f.endswith(".csv") and "_" not in f[5:]]
        self.assertLess(len(written), 4, written)
        # Python's own Ctrl-C handling is back after the call.
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)
        resumed = curio.run(self.file, slow + [f"output_dir={out}"], threads=1, progress=False,
                            resume=True)
        self.assertEqual(resumed.failed, 0)
        whole = curio.run(self.file, slow + [f"output_dir={self.root}/uninterrupted"], threads=1,
                          progress=False)
        for fold in range(4):
            name = os.path.join("slow", "tiny", f"fold_{fold:02d}.csv")
            with open(os.path.join(resumed.directory, name), "rb") as a, \
                    open(os.path.join(whole.directory, name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def test_errors_are_curio_errors(self):
        with self.assertRaises(curio.Error):
            curio.load_experiment(os.path.join(self.root, "missing.yaml"))
        env = curio.Env(self.file, fold=1)
        obs, _ = env.reset()
        with self.assertRaises(ValueError):
            env.step((obs["num_objects"], 0))
        env.close()

    def test_loose_actions_are_refused_naming_the_field(self):
        env = curio.Env(self.file, fold=0)
        env.reset()
        for action, error, text in [((np.bool_(True), 0), TypeError, "target must be an int"),
                                    ((0, "no"), TypeError, "concept must be an int"),
                                    ((0, 0, b"1"), TypeError, "reference must be an int"),
                                    ((0, 1.0), TypeError, "concept must be an int"),
                                    ((2 ** 40, 0), ValueError, "target 1099511627776 is out of range")]:
            with self.assertRaises(error) as caught:
                env.step(action)
            self.assertIn(text, str(caught.exception))
        obs, *_ = env.step((np.int64(0), np.int32(0)))  # NumPy integers are integers
        env.close()

    def test_a_second_thread_is_refused_not_a_crash(self):
        # step() lets go of the GIL; a second thread stepping, resetting or closing the same
        # Env used to corrupt its memory. Now exactly one is inside at a time, and the others
        # get a RuntimeError that says so.
        import threading

        env = curio.Env(self.file, fold=0)
        obs, _ = env.reset()
        refused, errors = [], []

        def stepper():
            nonlocal obs
            try:
                for _ in range(300):
                    obs, _, terminated, _, _ = env.step((0, 0, -1))
                    if terminated:
                        obs, _ = env.reset()
            except RuntimeError as e:
                refused.append(str(e))
            except Exception as e:  # anything else is a failure of the test
                errors.append(repr(e))

        threads = [threading.Thread(target=stepper) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        self.assertEqual(errors, [])
        self.assertTrue(refused, "no second thread was ever refused")
        self.assertIn("another thread is inside this Env", refused[0])
        env.close()


if __name__ == "__main__":
    unittest.main()
