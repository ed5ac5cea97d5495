# SPDX-License-Identifier: MIT
"""The cheapest Python policy: always the first entry. curio-bench --bench P times it to
give the cost of crossing into Python and back (state arrays, GIL, calls) on its own."""


class Constant:
    def __init__(self, params):
        pass

    def choose(self, state, rng):
        return 0, 0

    def observe(self, outcome):
        pass
