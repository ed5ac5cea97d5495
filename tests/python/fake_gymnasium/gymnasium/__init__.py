# SPDX-License-Identifier: MIT
"""A stand-in for Gymnasium's API surface that curio.Env uses (gymnasium.Env and the
spaces Box, Dict, MultiDiscrete, Sequence, with Gymnasium's constructor signatures), so that
tests/python can check the Gymnasium path where Gymnasium is not installed (it is not a
Debian package). Not Gymnasium: nothing here is its code."""
from . import spaces


class Env:
    metadata = {}
