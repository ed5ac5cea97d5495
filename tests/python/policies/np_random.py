# SPDX-License-Identifier: MIT
"""A random agent with NumPy's generator, usable both as a curio policy and as an agent
driving curio.Env (tests/python/env_test.py): the same seed gives the same choices."""
import numpy as np


class NpRandom:
    def __init__(self, params):
        self.gen = np.random.default_rng(int(params.get("seed", 0)))

    def pick(self, num_objects, num_concepts):
        target = int(self.gen.integers(num_objects))
        concept = int(self.gen.integers(num_concepts))
        reference = int(self.gen.integers(-1, num_objects))
        return target, concept, -1 if reference == target else reference

    def choose(self, state, rng):
        return self.pick(state.num_objects, state.num_concepts)
