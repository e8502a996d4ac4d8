"""Learned HFO players: a trained network behind the ``sim.policy.Policy`` interface.

``act`` plays one trial (the LSTM's hidden state lives from ``reset`` to the next ``reset``);
``act_batch`` plays many trials at once, one row per trial slot, and resets the hidden state of the
rows whose ``starts`` flag is set. Either way the LSTM carries its state through the whole trial and
starts every trial from zeros, as it was trained on whole trials.

``act`` runs the network in numpy (``NumpyNet``, the same layers and weights in float32): for one
observation of these small networks torch's per-operation overhead was nearly all of the cost, about
1 ms an action against tens of microseconds (``bench/policy_speed.py``). ``act_batch`` runs torch.
The two agree to float32 rounding (tests/test_agents_checkpoint.py), not bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from agents.hfo import checkpoint
from agents.hfo.checkpoint import CheckpointError
from sim.actions import Action
from sim.policy import Policy, SeatSpec


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (np.tanh(0.5 * x) + 1.0)


class NumpyNet:
    """A ``models.MLP`` or ``models.StackedLSTM`` for one observation at a time, in numpy: the
    module's weights copied as float32 arrays, the same equations (torch's LSTM gate order: input,
    forget, cell, output). ``step(x, state)`` returns the outputs and the state after the step
    (the LSTM's ``[(h, c), ...]`` per layer; ``None`` for the MLP and before a trial's first step)."""

    def __init__(self, model):
        def array(tensor) -> np.ndarray:
            return tensor.detach().cpu().numpy().astype(np.float32)

        self.recurrent = bool(getattr(model, "recurrent", False))
        if self.recurrent:
            self.cells = [
                (
                    array(layer.weight_ih_l0),
                    array(layer.weight_hh_l0),
                    array(layer.bias_ih_l0 + layer.bias_hh_l0),
                )
                for layer in model.layers
            ]
            self.readout = (array(model.readout.weight), array(model.readout.bias))
        else:
            self.linears = [(array(m.weight), array(m.bias)) for m in model.net if isinstance(m, torch.nn.Linear)]

    def step(self, x: np.ndarray, state=None):
        if not self.recurrent:
            last = len(self.linears) - 1
            for k, (weight, bias) in enumerate(self.linears):
                x = weight @ x + bias
                if k < last:
                    x = np.maximum(x, 0.0)
            return x, None
        new_state = []
        for k, (w_ih, w_hh, bias) in enumerate(self.cells):
            size = w_hh.shape[1]
            if state is None:
                h, c = np.zeros(size, np.float32), np.zeros(size, np.float32)
            else:
                h, c = state[k]
            gates = w_ih @ x + w_hh @ h + bias
            squashed = _sigmoid(gates)  # the input, forget and output gates (the cell's slice is unused)
            g = np.tanh(gates[2 * size : 3 * size])
            c = squashed[size : 2 * size] * c + squashed[:size] * g
            o = squashed[3 * size :]
            x = o * np.tanh(c)
            new_state.append((x, c))
        weight, bias = self.readout
        return weight @ x + bias, new_state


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
        self._numpy = NumpyNet(model)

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
        x = np.asarray(observation, dtype=np.float32)
        if x.shape != (self.input_size,):
            self._check(x[None])  # raises, naming the size expected
        outputs, self._single_state = self._numpy.step(x, self._single_state)
        kind, power, direction = self.encoding.decode_one(outputs)
        return Action(kind, power, direction)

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
        """The single-trial hidden state (for tests and inspection): per LSTM layer ``(h, c)`` as
        numpy arrays; None for the MLP."""
        return self._single_state


def load_policy(path, *, name: str | None = None) -> LearnedPolicy:
    """A learned policy from a checkpoint file; a broken or mismatched file raises
    ``CheckpointError`` naming the problem."""
    model, encoding, header = checkpoint.load(path)
    return LearnedPolicy(model, encoding, header, name=name or header.get("name") or Path(path).stem)
