# SPDX-License-Identifier: MIT
"""Imports NumPy inside the embedded interpreter (its extension modules need libpython's
symbols made global by the plug-in) and asks about the most uncertain entry."""
import numpy as np


class NumpyGreedy:
    asks_one_hop = False

    def __init__(self, params):
        self.params = params

    def choose(self, state, rng):
        k, a = np.unravel_index(int(np.argmax(state.entropy)), state.entropy.shape)
        return int(k), int(a)
