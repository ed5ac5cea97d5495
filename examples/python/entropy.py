# SPDX-License-Identifier: MIT
"""The Entropy baseline (paper section 5.2) as a Python policy.

A line-for-line port of plugins/policies/entropy/entropy_policy.cpp: with the same seed its
fold CSVs are byte-identical to the C++ plug-in's (tests/python). That needs the same draws
from the same generator in the same order (rng is curio's own Rng) and the same floating
point: the weights are the engine's own entropies (state.entropy), and everything computed
here is computed in the C++ code's order with math.log, which is the C library's log as
std::log is (NumPy's vectorised log may differ in the last bit).

    {label: Entropy (Python), type: python,
     params: {file: examples/python/entropy.py, class: Entropy, reference_rate: 0.5}}
"""
import math

REDRAWS = 16  # draws with skip_refused, as the C++ policy's kRedraws


class Entropy:
    def __init__(self, params):
        self.reference_rate = float(params.get("reference_rate", 0.5))
        self.question_vision = bool(params.get("question_vision", False))
        self.skip_refused = bool(params.get("skip_refused", False))
        unknown = set(params) - {"reference_rate", "question_vision", "skip_refused"}
        if unknown:
            raise ValueError(f"unknown params {sorted(unknown)}")
        if not 0 <= self.reference_rate <= 1:
            raise ValueError("reference_rate must lie in [0, 1]")
        self.log_n = None

    def choose(self, state, rng):
        objects, concepts = state.num_objects, state.num_concepts
        if self.log_n is None or len(self.log_n) != concepts:
            self.log_n = [math.log(float(n)) for n in state.num_states.tolist()]
        entropy = state.entropy.tolist()  # H(p_k^a), 0 for one-hot entries
        if self.question_vision:
            weights = [self._target_uncertainty(state, entropy, k, a) * self.log_n[a]
                       for k in range(objects) for a in range(concepts)]
        else:
            weights = [h for row in entropy for h in row]

        def draw():
            slot = rng.categorical(weights)
            target, concept, reference = slot // concepts, slot % concepts, -1
            if objects > 1 and rng.uniform() < self.reference_rate:
                ref_weights = [0.0] * objects
                for j in range(objects):
                    if j != target:
                        ref_weights[j] = 1.0 - self._object_uncertainty(entropy[j]) + 1e-3
                reference = rng.categorical(ref_weights)
            return target, concept, reference

        choice = draw()
        n = 0
        while self.skip_refused and n < REDRAWS and state.is_refused(*choice):
            choice = draw()
            n += 1
        return choice

    def _normalized(self, h, a):
        return h / self.log_n[a] if self.log_n[a] > 0 else 0.0

    def _object_uncertainty(self, row):
        # curio::object_uncertainty: a running sum, then the mean (not math.fsum: its
        # exact rounding would differ from C++'s).
        s = 0.0
        for a, h in enumerate(row):
            s += self._normalized(h, a)
        return s / len(row) if row else 0.0

    def _target_uncertainty(self, state, entropy, k, a):
        # curio::target_uncertainty with question_vision: an entry f_v set one-hot keeps the
        # entropy of the visual belief it came from.
        if state.known[k, a] < 0:
            return self._normalized(entropy[k][a], a)
        if state.source[k, a] != 1:
            return 0.0
        h = 0.0
        for q in state.visual[k, a, : state.num_states[a]].tolist():
            if q > 0.0:
                h -= q * math.log(q)
        return self._normalized(h, a)
