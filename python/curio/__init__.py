# SPDX-License-Identifier: MIT
"""curio from Python (docs/python.md).

    import curio
    results = curio.run("experiments/quick.yaml", ["protocol.folds=2"])
    results.summary["results"]            # summary.json
    results.curve("Random", "standard_test", 0)   # mean recall per round, rounds 0..T
    results.comparisons                    # paired tests between policies

    env = curio.Env("experiments/quick.yaml", fold=0)
    obs, info = env.reset()
    while True:
        obs, reward, terminated, truncated, info = env.step((0, 0, None))
        if terminated:
            break

Env follows Gymnasium's reset/step protocol without depending on Gymnasium: the
observation is a dict of NumPy arrays (the round state a Python policy sees), the action a
(target, concept, reference) choice, the reward the engine's S_t - S_{t-1}.
"""
import csv
import json
import math
import os
import re

import numpy as np

from ._curio import Env as _EngineEnv
from ._curio import Error, __version__, load_experiment, run_experiment
from ._curio import _fold_error_name, _fold_file_name, _label_directory, _unit_directory

try:  # Gymnasium is optional (not a Debian package): with it, Env is a gymnasium.Env.
    import gymnasium as _gym
except ImportError:
    _gym = None

__all__ = ["Env", "Error", "Results", "load_experiment", "read_results", "run", "run_experiment"]


def run(file, overrides=(), *, threads=-1, progress=True, force=False, resume=False):
    """Runs an experiment as curio-run does (overrides: "key=value" strings, as --set) and
    returns its Results. Progress lines go to stderr, one per finished fold."""
    overrides = list(overrides)
    try:
        experiment = load_experiment(file, overrides)
        failed = run_experiment(file, overrides, threads=threads, progress=progress,
                                force=force, resume=resume)
    except Error as e:
        raise Error(_in_python_words(str(e))) from None
    except KeyboardInterrupt as e:
        if not e.args:  # Python's own, outside the engine's run
            raise
        raise KeyboardInterrupt(_in_python_words(str(e))) from None
    results = read_results(experiment["results_dir"])
    results.failed = failed
    return results


def _in_python_words(message):
    """The engine's messages name curio-run's flags; a Python caller passes keywords."""
    for flag, keyword in (("--resume", "resume=True"), ("--force", "force=True"),
                          ("--threads", "threads="), ("--set", "overrides")):
        message = re.sub(re.escape(flag) + r"(?![\w-])", keyword, message)
    return message.replace("curio-run", "curio.run")


def _space_description(obs):
    """The observation and action spaces of the image `obs` belongs to, as plain data: for
    each array its shape, dtype and bounds (K objects, C concepts, S the most states)."""
    k, c = obs["num_objects"], obs["num_concepts"]
    s = int(obs["beliefs"].shape[2]) if obs["beliefs"].ndim == 3 else 0
    observation = {
        "beliefs": {"shape": (k, c, s), "dtype": "float64", "low": 0.0, "high": 1.0},
        "visual": {"shape": (k, c, s), "dtype": "float64", "low": 0.0, "high": 1.0},
        # nats: at most log S, a uniform belief over the most states (plus rounding)
        "entropy": {"shape": (k, c), "dtype": "float64", "low": 0.0,
                    "high": math.log(max(s, 1)) + 1e-9},
        "source": {"shape": (k, c), "dtype": "int8", "low": 0, "high": 2},
        "known": {"shape": (k, c), "dtype": "int32", "low": -1, "high": max(s - 1, 0)},
        "boxes": {"shape": (k, 4), "dtype": "float64", "low": 0.0, "high": float("inf")},
        "num_states": {"shape": (c,), "dtype": "int32", "low": 1, "high": max(s, 1)},
        "refused": {"shape": (None, 3), "dtype": "int32", "low": -1, "high": max(k - 1, 0)},
        "round": {"shape": (), "dtype": "int64", "low": 1, "high": obs["budget"]},
        "budget": {"shape": (), "dtype": "int64", "low": 1, "high": obs["budget"]},
        "num_objects": {"shape": (), "dtype": "int64", "low": k, "high": k},
        "num_concepts": {"shape": (), "dtype": "int64", "low": c, "high": c},
    }
    # (target, concept, reference): reference K stands for "none" (a zero-hop question).
    action = {"nvec": (k, c, k + 1), "reference_none": k}
    return observation, action


def _gym_spaces(observation, action):
    spaces = _gym.spaces
    out = {}
    for name, d in observation.items():
        if name == "refused":
            out[name] = spaces.Sequence(spaces.Box(d["low"], d["high"], (3,), np.int32))
        else:
            out[name] = spaces.Box(d["low"], d["high"], d["shape"], np.dtype(d["dtype"]))
    return spaces.Dict(out), spaces.MultiDiscrete(action["nvec"])


class Env(_gym.Env if _gym else object):
    """One fold's episode of an experiment, driven round by round (docs/python.md).

    reset() / step() follow Gymnasium's protocol; with Gymnasium installed this is a
    gymnasium.Env. The object count K changes from image to image, so `observation_space`
    and `action_space` describe the current image (info["space_changed"] is True on the
    step that begins a new image), and info["action_mask"] is the legal (target, concept,
    reference) choices as a K x C x (K + 1) boolean array, reference K meaning none.
    Without Gymnasium the spaces are plain dicts of shapes, dtypes and bounds."""

    metadata = {"render_modes": []}

    def __init__(self, file, overrides=(), dataset="", fold=0, replicate=0):
        self._engine = _EngineEnv(os.fspath(file), list(overrides), dataset, fold, replicate)
        self.observation_space = None
        self.action_space = None
        self._objects = None

    def __getattr__(self, name):  # num_images, rounds, seed, dataset, concepts
        if name == "_engine":
            raise AttributeError(name)
        return getattr(self._engine, name)

    def _describe(self, obs, info):
        if obs is None:
            return
        changed = obs["num_objects"] != self._objects
        if changed:
            observation, action = _space_description(obs)
            if _gym:
                self.observation_space, self.action_space = _gym_spaces(observation, action)
            else:
                self.observation_space, self.action_space = observation, action
            self._objects = obs["num_objects"]
        info["space_changed"] = changed
        info["action_mask"] = self.action_mask(obs)

    @staticmethod
    def action_mask(obs):
        """The legal choices of `obs`'s round: mask[target, concept, reference] with
        reference K for none; a question about an object relative to itself is illegal."""
        k, c = obs["num_objects"], obs["num_concepts"]
        mask = np.ones((k, c, k + 1), dtype=bool)
        for t in range(k):
            mask[t, :, t] = False
        return mask

    def reset(self, *, seed=None, options=None):
        obs, info = self._engine.reset(seed=seed, options=options)
        self._objects = None
        self._describe(obs, info)
        return obs, info

    def step(self, action):
        # A MultiDiscrete action names "no reference" as K; the engine takes None for it.
        if (not isinstance(action, (str, bytes)) and hasattr(action, "__len__")
                and len(action) == 3 and self._objects is not None):
            ref = action[2]
            if ref is not None and isinstance(ref, (int, np.integer)) and int(ref) == self._objects:
                action = (action[0], action[1], None)
        obs, reward, terminated, truncated, info = self._engine.step(action)
        self._describe(obs, info)
        return obs, reward, terminated, truncated, info

    def close(self):
        self._engine.close()


def label_directory(label):
    """The folder of a policy's label (docs/results-format.md): lower case, every run of
    other characters one underscore; curio-run's own rule (curio/engine/results/layout.hpp)."""
    return _label_directory(label)


class Results:
    """A results directory written by curio-run (docs/results-format.md)."""

    def __init__(self, directory):
        self.directory = os.fspath(directory)
        with open(os.path.join(self.directory, "summary.json"), encoding="utf-8") as f:
            self.summary = json.load(f)
        manifest = os.path.join(self.directory, "manifest.json")
        self.manifest = None
        if os.path.exists(manifest):
            with open(manifest, encoding="utf-8") as f:
                self.manifest = json.load(f)
        # Failed folds: the manifest's count, else the fold_NN.error files on disk.
        self.failed = (self.manifest or {}).get("failed_folds")
        if not isinstance(self.failed, int):
            self.failed = sum(1 for _, _, names in os.walk(self.directory)
                              for name in names if (m := re.fullmatch(r"fold_(\d+)\.error", name))
                              and name == _fold_error_name(int(m.group(1))))

    @property
    def comparisons(self):
        return self.summary.get("comparisons", [])

    @property
    def policies(self):
        return list(dict.fromkeys(r["policy"] for r in self.summary.get("results", [])))

    def metric(self, policy, split, metric):
        """The summary entry of (policy, split, metric), e.g. ("Random", "standard", "R@10")."""
        rows = self.summary.get("results", [])
        for r in rows:
            if r["policy"] == policy and r["split"] == split and r["metric"] == metric:
                return r
        # Name the first of the three that matches nothing, with what there is.
        for name, value, field in (("policy", policy, "policy"), ("split", split, "split"),
                                   ("metric", metric, "metric")):
            known = list(dict.fromkeys(r[field] for r in rows))
            if value not in known:
                raise KeyError(f"no {name} {value!r} in {self.directory}/summary.json; "
                               f"its {name}s: " + ", ".join(repr(k) for k in known))
        raise KeyError(f"no entry for ({policy!r}, {split!r}, {metric!r}) in "
                       f"{self.directory}/summary.json")

    def fold_rows(self, policy, dataset, fold, seed_dir=""):
        path = os.path.join(_unit_directory(self.directory, policy, dataset, seed_dir),
                            _fold_file_name(fold))
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))

    def curve(self, policy, dataset, fold, seed_dir=""):
        """Mean graph recall over the fold's images after each round 0..T, as an array."""
        rows = self.fold_rows(policy, dataset, fold, seed_dir)
        rounds = max(int(r["round"]) for r in rows)
        total = np.zeros(rounds + 1)
        count = np.zeros(rounds + 1)
        for r in rows:
            t = int(r["round"])
            total[t] += float(r["recall"])
            count[t] += 1
        return total / np.maximum(count, 1)

    def final_recalls(self, policy, dataset, fold, seed_dir=""):
        """S_T of every image of the fold, in order, as an array."""
        rows = self.fold_rows(policy, dataset, fold, seed_dir)
        rounds = max(int(r["round"]) for r in rows)
        return np.array([float(r["recall"]) for r in rows if int(r["round"]) == rounds])

    def curves(self, policy, dataset):
        """Every fold's curve on disk, as a folds x (T + 1) array."""
        folder = _unit_directory(self.directory, policy, dataset)
        folds = sorted(int(m.group(1)) for name in os.listdir(folder)
                       if (m := re.fullmatch(r"fold_(\d+)\.csv", name))
                       and name == _fold_file_name(int(m.group(1))))
        return np.stack([self.curve(policy, dataset, f) for f in folds])


def read_results(directory):
    return Results(directory)
