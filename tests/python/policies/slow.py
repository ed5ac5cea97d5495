# SPDX-License-Identifier: MIT
"""Asks about the first unknown entry, slowly (tests/python: a run long enough to be
interrupted by Ctrl-C part way)."""
import time


class Slow:
    def __init__(self, params):
        pass

    def choose(self, state, rng):
        time.sleep(0.02)
        for k in range(state.known.shape[0]):
            for a in range(state.known.shape[1]):
                if state.known[k, a] < 0:
                    return k, a, None
        return 0, 0, None
