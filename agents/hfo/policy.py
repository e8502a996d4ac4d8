"""Learned HFO players: a trained network behind the ``sim.policy.Policy`` interface.

``act`` plays one trial (the LSTM's hidden state lives from ``reset`` to the next ``reset``);
``act_batch`` plays many trials at once, one row per trial slot, and resets the hidden state of the
rows whose ``starts`` flag is set. Either way the LSTM carries its state through the whole trial and
starts every trial from zeros, as it was trained on whole trials.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from agents.hfo import checkpoint
from agents.hfo.checkpoint import CheckpointError
from sim.actions import Action
from sim.policy import Policy, SeatSpec


class LearnedPolicy(Policy):
    batched = True  #: decides for many trials at once: agents.hfo.rollout calls act_batch

    def __init__(self, model, encoding, header: dict | None = None, *, name: str | None = None):
        self.model, self.encoding, self.header = model, encoding, header or {}
        self.model.eval()
        self.name = name or self.header.get("name") or self.header.get("model", "learned")
        self.recurrent = bool(getattr(model, "recurrent", False))
        self.spec = None
        self._single_state = None
        self._batch_state = None

    @property
    def input_size(self) -> int:
        return int(self.model.input_size)

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        if spec is not None and spec.observation_size and spec.observation_size != self.input_size:
            features = self.header.get("features", {})
            raise CheckpointError(
                f"policy {self.name!r} was trained on {self.input_size} features "
                f"({features.get('teammates', '?')} teammates, {features.get('opponents', '?')} opponents) but "
                f"this seat observes {spec.observation_size} ({spec.teammates} teammates, {spec.opponents} "
                "opponents)"
            )
        self.spec = spec
        self._single_state = None

    def _check(self, observations: np.ndarray) -> np.ndarray:
        observations = np.asarray(observations, dtype=np.float32)
        if observations.ndim != 2 or observations.shape[1] != self.input_size:
            raise ValueError(
                f"policy {self.name!r} expects observations of size {self.input_size}, got shape {observations.shape}"
            )
        return observations

    @torch.no_grad()
    def _forward(self, observations: np.ndarray, state):
        x = torch.from_numpy(observations)
        if self.recurrent:
            outputs, state = self.model(x[:, None, :], state)
            outputs = outputs[:, 0]
        else:
            outputs, state = self.model(x)
        return self.encoding.decode(outputs.numpy()), state

    def act(self, observation: np.ndarray) -> Action:
        actions, self._single_state = self._forward(self._check(np.asarray(observation)[None]), self._single_state)
        kind, power, direction = actions[0]
        return Action(int(kind), float(power), float(direction))

    def act_batch(self, observations: np.ndarray, starts: np.ndarray) -> np.ndarray:
        observations = self._check(observations)
        starts = np.asarray(starts, dtype=bool)
        if self.recurrent:
            n = len(observations)
            if self._batch_state is None or self._batch_state[0][0].shape[1] != n:
                if not starts.all():
                    raise ValueError(
                        f"the batch changed size to {n} while trials were running: "
                        "act_batch needs one fixed row per trial slot"
                    )
                self._batch_state = self.model.initial_state(n)
            if starts.any():
                rows = torch.from_numpy(starts)
                for h, c in self._batch_state:
                    h[:, rows] = 0.0
                    c[:, rows] = 0.0
        actions, state = self._forward(observations, self._batch_state)
        if self.recurrent:
            self._batch_state = state
        return actions

    def state_snapshot(self):
        """The single-trial hidden state (for tests and inspection); None for the MLP."""
        return self._single_state


def load_policy(path, *, name: str | None = None) -> LearnedPolicy:
    """A learned policy from a checkpoint file; a broken or mismatched file raises
    ``CheckpointError`` naming the problem."""
    model, encoding, header = checkpoint.load(path)
    return LearnedPolicy(model, encoding, header, name=name or header.get("name") or Path(path).stem)
