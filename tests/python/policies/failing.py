# SPDX-License-Identifier: MIT
"""Raises in choose() in round 3 of the first episode the process runs (tests/python: with
one thread that is fold 0, and fold 1 must still be written)."""
failed = False


def explode(round_):
    raise RuntimeError(f"deliberate failure in round {round_}")


class FailsOnce:
    def __init__(self, params):
        self.fail = False

    def begin_episode(self, info):
        global failed
        self.fail = not failed and info.num_images > 0
        failed = True

    def choose(self, state, rng):
        if self.fail and state.round == 3:
            explode(state.round)
        return 0, 0, None
