"""Action encodings: how a network's output vector maps to and from ``(type, power, direction)``.

``thesis``: the thesis's 6-output regression layout ``[dash power/100, dash direction/180,
turn/180, tackle/180, kick power/100, kick direction/180]``, trained with MSE against a target that
holds the demonstrated action's parameters in its own slots and zeros elsewhere. Decoding takes
the argmax over the six raw outputs (0, 1 -> DASH, 2 -> TURN, 3 -> TACKLE, 4, 5 -> KICK) and reads
the parameters from the same vector, as the thesis's agent did (so a weak kick, target 0.2, competes
with a dash direction: a defect kept for a faithful reproduction).

``typed`` (the default): a classifier over the six action types and, per type, a classifier over
21 power classes (-100, -90, ..., 100) with a regressed offset within the class (in class units,
[-0.5, 0.5]) and the direction regressed as ``(sin, cos)``; only the demonstrated type's parameters
are trained (cross-entropy for the classes, MSE for the rest). Decoding takes the most likely type,
that type's most likely power class plus its offset, and ``atan2`` of the direction pair. Why
classes for the power: a teacher whose power jumps (the thesis's teacher kicks 20 to dribble and 100
to shoot, switching at a distance to goal) makes a regressor average the two near the switch, and
a half-power shot is the easiest ball for a goalie; a classifier picks one of the two. The direction
is a unit vector so that -179 and 179 degrees are neighbours.
"""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as functional

from sim.actions import NUM_ACTION_TYPES, ActionType


class Encoding:
    """Base class. ``encode`` turns (N, 3) actions into (N, target_size) float32 targets;
    ``loss`` compares (..., output_size) network outputs with targets over a mask; ``decode`` turns
    (N, output_size) outputs back into (N, 3) actions."""

    name = "encoding"
    output_size = 0
    target_size = 0

    def encode(self, actions: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def loss(self, outputs: torch.Tensor, targets: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        raise NotImplementedError

    def decode(self, outputs: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def decode_one(self, outputs: np.ndarray) -> tuple[int, float, float]:
        """``decode`` for one output vector, as ``(type, power, direction)``: the same rule
        written for a single row (a player deciding one cycle at a time), without the batch's
        array overhead."""
        kind, power, direction = self.decode(np.asarray(outputs)[None])[0]
        return int(kind), float(power), float(direction)


def _clip_one(power: float, direction: float) -> tuple[float, float]:
    """``_clip`` for one action (NaN stays NaN, as with ``np.clip``)."""
    return min(max(power, -100.0), 100.0), min(max(direction, -180.0), 180.0)


def _masked_mean(values: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    """Mean of per-step ``values`` (any leading shape) over the steps where ``mask`` is true."""
    if mask is None:
        return values.mean()
    mask = mask.to(values.dtype)
    return (values * mask).sum() / mask.sum().clamp_min(1.0)


class ThesisEncoding(Encoding):
    name = "thesis"
    output_size = 6
    target_size = 6
    #: output slot -> action type, as the thesis's agent decoded its argmax
    SLOT_TYPES = (
        ActionType.DASH,
        ActionType.DASH,
        ActionType.TURN,
        ActionType.TACKLE,
        ActionType.KICK,
        ActionType.KICK,
    )

    def encode(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        targets = np.zeros((len(actions), 6), dtype=np.float32)
        kind, power, direction = actions[:, 0].astype(int), actions[:, 1] / 100.0, actions[:, 2] / 180.0
        rows = np.arange(len(actions))
        dash, turn, tackle, kick = (
            kind == ActionType.DASH,
            kind == ActionType.TURN,
            kind == ActionType.TACKLE,
            kind == ActionType.KICK,
        )
        targets[rows[dash], 0], targets[rows[dash], 1] = power[dash], direction[dash]
        targets[rows[turn], 2] = direction[turn]
        targets[rows[tackle], 3] = direction[tackle]
        targets[rows[kick], 4], targets[rows[kick], 5] = power[kick], direction[kick]
        return targets

    def loss(self, outputs, targets, mask=None):
        return _masked_mean(((outputs - targets) ** 2).mean(dim=-1), mask)

    def decode(self, outputs):
        outputs = np.asarray(outputs, dtype=np.float64)
        slot = outputs.argmax(axis=1)
        kind = np.array(self.SLOT_TYPES, dtype=np.float64)[slot]
        actions = np.zeros((len(outputs), 3))
        actions[:, 0] = kind
        dash, turn, tackle, kick = (
            kind == ActionType.DASH,
            kind == ActionType.TURN,
            kind == ActionType.TACKLE,
            kind == ActionType.KICK,
        )
        actions[dash, 1], actions[dash, 2] = 100 * outputs[dash, 0], 180 * outputs[dash, 1]
        actions[turn, 2] = 180 * outputs[turn, 2]
        actions[tackle, 2] = 180 * outputs[tackle, 3]
        actions[kick, 1], actions[kick, 2] = 100 * outputs[kick, 4], 180 * outputs[kick, 5]
        return _clip(actions)

    def decode_one(self, outputs):
        o = np.asarray(outputs, dtype=np.float64)
        kind = self.SLOT_TYPES[int(o.argmax())]
        power, direction = {
            ActionType.DASH: (100 * o[0], 180 * o[1]),
            ActionType.TURN: (0.0, 180 * o[2]),
            ActionType.TACKLE: (0.0, 180 * o[3]),
            ActionType.KICK: (100 * o[4], 180 * o[5]),
        }[kind]
        return (int(kind), *_clip_one(float(power), float(direction)))


class TypedEncoding(Encoding):
    name = "typed"
    #: power classes every 10 units from -100 to 100; an offset within the class refines it
    POWER_CENTRES = np.arange(-100.0, 100.1, 10.0)
    POWER_STEP = 10.0
    PER_TYPE = len(POWER_CENTRES) + 3  #: power class logits, power offset, sin, cos
    output_size = NUM_ACTION_TYPES * (1 + PER_TYPE)  #: 6 type logits, then 24 per type
    target_size = 5  #: type, power class, power offset (in classes), sin direction, cos direction

    def __init__(self, parameter_weight: float = 1.0):
        #: weight of the regressed parameters (offset, direction) against the two classifications
        self.parameter_weight = parameter_weight

    def encode(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        power = np.clip(actions[:, 1], -100.0, 100.0)
        power_class = np.clip(np.round((power + 100.0) / self.POWER_STEP), 0, len(self.POWER_CENTRES) - 1)
        offset = (power - self.POWER_CENTRES[power_class.astype(int)]) / self.POWER_STEP
        radians = np.radians(actions[:, 2])
        return np.stack([actions[:, 0], power_class, offset, np.sin(radians), np.cos(radians)], axis=1).astype(
            np.float32
        )

    def _split(self, outputs):
        logits = outputs[..., :NUM_ACTION_TYPES]
        per_type = outputs[..., NUM_ACTION_TYPES:].unflatten(-1, (NUM_ACTION_TYPES, self.PER_TYPE))
        return logits, per_type

    def loss(self, outputs, targets, mask=None):
        logits, per_type = self._split(outputs)
        kind = targets[..., 0].long()
        classes = len(self.POWER_CENTRES)
        type_loss = functional.cross_entropy(
            logits.reshape(-1, NUM_ACTION_TYPES), kind.reshape(-1), reduction="none"
        ).reshape(kind.shape)
        # only the demonstrated type's parameters are trained
        chosen = torch.gather(per_type, -2, kind[..., None, None].expand(*kind.shape, 1, self.PER_TYPE)).squeeze(-2)
        power_loss = functional.cross_entropy(
            chosen[..., :classes].reshape(-1, classes), targets[..., 1].long().reshape(-1), reduction="none"
        ).reshape(kind.shape)
        regression = ((chosen[..., classes:] - targets[..., 2:]) ** 2).mean(dim=-1)
        return _masked_mean(type_loss + power_loss + self.parameter_weight * regression, mask)

    def decode(self, outputs):
        outputs = np.asarray(outputs, dtype=np.float64)
        classes = len(self.POWER_CENTRES)
        kind = outputs[:, :NUM_ACTION_TYPES].argmax(axis=1)
        per_type = outputs[:, NUM_ACTION_TYPES:].reshape(len(outputs), NUM_ACTION_TYPES, self.PER_TYPE)
        chosen = per_type[np.arange(len(outputs)), kind]
        power_class = chosen[:, :classes].argmax(axis=1)
        offset = np.clip(chosen[:, classes], -0.5, 0.5)
        power = self.POWER_CENTRES[power_class] + self.POWER_STEP * offset
        direction = np.degrees(np.arctan2(chosen[:, classes + 1], chosen[:, classes + 2]))
        return _clip(np.stack([kind.astype(np.float64), power, direction], axis=1))

    def decode_one(self, outputs):
        o = np.asarray(outputs, dtype=np.float64)
        classes = len(self.POWER_CENTRES)
        kind = int(o[:NUM_ACTION_TYPES].argmax())
        start = NUM_ACTION_TYPES + kind * self.PER_TYPE
        chosen = o[start : start + self.PER_TYPE].tolist()
        power_class = int(np.argmax(o[start : start + classes]))
        offset = min(max(chosen[classes], -0.5), 0.5)
        power = float(self.POWER_CENTRES[power_class]) + self.POWER_STEP * offset
        direction = math.degrees(math.atan2(chosen[classes + 1], chosen[classes + 2]))
        return (kind, *_clip_one(power, direction))


def _clip(actions: np.ndarray) -> np.ndarray:
    actions[:, 1] = np.clip(actions[:, 1], -100.0, 100.0)
    actions[:, 2] = np.clip(actions[:, 2], -180.0, 180.0)
    return actions


ENCODINGS = {"thesis": ThesisEncoding, "typed": TypedEncoding}


def make_encoding(name: str, parameter_weight: float = 1.0) -> Encoding:
    if name not in ENCODINGS:
        raise ValueError(f"unknown action encoding {name!r}; choose from {', '.join(ENCODINGS)}")
    return TypedEncoding(parameter_weight) if name == "typed" else ENCODINGS[name]()


__all__ = ["ENCODINGS", "Encoding", "ThesisEncoding", "TypedEncoding", "make_encoding"]
