# SPDX-License-Identifier: MIT
"""Writes the params it was built with, each as (type name, repr), to the file its `out`
param names (tests/python: params keep YAML's types)."""
import json


class ParamsEcho:
    def __init__(self, params):
        with open(params["out"], "w", encoding="utf-8") as f:
            json.dump({k: [type(v).__name__, repr(v)] for k, v in params.items()}, f)

    def choose(self, state, rng):
        return 0, 0, None
