# SPDX-License-Identifier: MIT
"""Tries to write the engine's state through every array a round hands it; raises when one
lets it (tests/python: the arrays are read-only, for good)."""
NAMES = ("beliefs", "entropy", "visual", "boxes", "source", "known", "num_states", "refused")


class Tamper:
    def __init__(self, params):
        pass

    def choose(self, state, rng):
        for name in NAMES:
            a = getattr(state, name)
            if a.size == 0:
                continue
            try:
                a.flags.writeable = True
                a.flat[0] = a.flat[0]
            except ValueError:
                continue
            raise RuntimeError(f"state.{name} could be written")
        return 0, 0, None
