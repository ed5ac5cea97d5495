# SPDX-License-Identifier: MIT
"""Classes that curio must refuse with a located message (tests/python)."""


class NoChoose:
    def __init__(self, params):
        pass


class WrongReturn:
    def __init__(self, params):
        pass

    def choose(self, state, rng):
        return "the red one"


class Params:
    """Checks that extra params arrive typed, as YAML reads them."""

    def __init__(self, params):
        expected = {"count": 3, "rate": 0.25, "flag": True, "name": "x y", "items": [1, 2]}
        if params != expected:
            raise ValueError(f"params {params!r} != {expected!r}")

    def choose(self, state, rng):
        assert state.beliefs.shape[:2] == state.entropy.shape
        assert state.boxes.shape == (state.num_objects, 4)
        assert 1 <= state.round <= state.budget
        return rng.below(state.num_objects), rng.below(state.num_concepts)
