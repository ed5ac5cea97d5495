# SPDX-License-Identifier: MIT
"""A small learned question policy in PyTorch, trained by REINFORCE (docs/python.md).

Each memory entry (object k, concept a) is scored by a linear layer over a few features of
the round state (is it still unknown, its normalised entropy, its object's uncertainty, how
confident the visual system was, was a question about its object refused); the policy is a softmax over the entries and asks
zero-hop questions. Trained with curio-train, it samples entries with curio's own Rng and
updates once per episode from the rewards the engine gives (S_t - S_{t-1}, discounted
within each image); evaluated, it asks about the best-scoring entry.

    {label: REINFORCE, type: python,
     params: {file: examples/python/reinforce_torch.py, class: Reinforce,
              checkpoint: reinforce.ckpt}}
"""
import io

import numpy as np
import torch

FEATURES = 6


class Reinforce:
    asks_one_hop = False
    trainable = True

    def __init__(self, params):
        self.learning_rate = float(params.get("learning_rate", 0.05))
        self.gamma = float(params.get("gamma", 0.5))
        # One thread: curio-run and curio-train already run folds and episodes side by side,
        # and torch's own threads would make a fold's timing depend on the others.
        torch.set_num_threads(1)
        torch.manual_seed(int(params.get("seed", 0)))
        self.net = torch.nn.Linear(FEATURES, 1)
        # Zero weights: the untrained policy is uniform over every entry, known ones too.
        torch.nn.init.zeros_(self.net.weight)
        torch.nn.init.zeros_(self.net.bias)
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=self.learning_rate)
        self.training = False
        self.stats = {}
        self.log_probs, self.rewards, self.image_starts = [], [], []

    def begin_episode(self, info):
        self.training = info.training
        self.log_probs, self.rewards, self.image_starts = [], [], []

    def begin_image(self, num_objects, num_concepts):
        self.image_starts.append(len(self.rewards))

    def features(self, state):
        log_n = np.log(state.num_states.astype(np.float64))
        h = state.entropy / log_n                    # K x A, 1 uniform .. 0 one-hot
        unknown = (state.known < 0).astype(np.float64)
        confidence = state.visual.max(axis=2)        # how sure f_v was
        object_uncertainty = np.repeat(h.mean(axis=1, keepdims=True), h.shape[1], axis=1)
        # An object whose zero-hop question was refused (the Oracle could not tell which
        # object "the thing" is) is refused again while nothing more is known about it.
        refused = np.zeros(h.shape)
        if len(state.refused):
            refused[state.refused[:, 0], :] = 1.0
        x = np.stack([unknown, h, object_uncertainty, confidence, 1.0 - unknown, refused], axis=-1)
        return torch.from_numpy(x.reshape(-1, FEATURES).astype(np.float32))

    def choose(self, state, rng):
        concepts = state.num_concepts
        logits = self.net(self.features(state)).squeeze(-1)
        if self.training:
            probs = torch.softmax(logits, dim=0)
            slot = rng.categorical(probs.detach().double().numpy())
            self.log_probs.append(torch.log(probs[slot] + 1e-12))
        else:
            slot = int(torch.argmax(logits))
        return slot // concepts, slot % concepts

    def observe(self, outcome):
        if self.training:
            self.rewards.append(outcome.reward)

    def end_episode(self):
        if not self.training or not self.rewards:
            return
        returns = np.zeros(len(self.rewards))
        ends = self.image_starts[1:] + [len(self.rewards)]
        for start, end in zip(self.image_starts, ends):
            g = 0.0
            for t in range(end - 1, start - 1, -1):
                g = self.rewards[t] + self.gamma * g
                returns[t] = g
        advantage = torch.from_numpy(returns - returns.mean()).float()
        if advantage.numel() > 1 and float(advantage.std()) > 0:
            advantage = advantage / advantage.std()
        loss = -(torch.stack(self.log_probs) * advantage).mean()
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()
        self.stats = {"loss": float(loss), "mean_return": float(returns.mean()),
                      "w_unknown": float(self.net.weight[0, 0])}

    def training_stats(self):
        return self.stats

    def save_state(self):
        buffer = io.BytesIO()
        torch.save({"net": self.net.state_dict(), "optimizer": self.optimizer.state_dict()}, buffer)
        return buffer.getvalue()

    def load_state(self, data):
        state = torch.load(io.BytesIO(data))
        self.net.load_state_dict(state["net"])
        self.optimizer.load_state_dict(state["optimizer"])
