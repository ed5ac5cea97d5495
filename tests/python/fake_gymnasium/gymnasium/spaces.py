# SPDX-License-Identifier: MIT
"""Stand-ins for gymnasium.spaces with the same constructor arguments (see __init__.py)."""
import numpy as np


class Box:
    def __init__(self, low, high, shape=None, dtype=np.float32):
        self.low, self.high, self.shape, self.dtype = low, high, tuple(shape), np.dtype(dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high))


class Dict:
    def __init__(self, spaces):
        self.spaces = dict(spaces)


class MultiDiscrete:
    def __init__(self, nvec):
        self.nvec = np.asarray(nvec, dtype=np.int64)


class Sequence:
    def __init__(self, space):
        self.feature_space = space
