"""Direct imitation of a room teacher with the thesis's CNN (``networks.ThesisCNN``), and evaluation.

The network is trained with RMSprop on cross-entropy against teacher actions; ``train_classifier``
returns its learning curve (loss and accuracy per epoch, on the training set and on held-out
frames of other rounds).

``downsample`` averages 2x2 (or kxk) pixel blocks before the network; 1 keeps the 120x90 frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from agents.navigation.networks import ThesisCNN, frames_tensor
from sim.arenas.tasks import Outcome, RoomArena
from sim.policy import Policy
from teachers.navigation import AIM_TOLERANCE_DEG, RoomTeacher


def downsample_frames(frames: np.ndarray, factor: int) -> np.ndarray:
    """Average ``factor`` x ``factor`` blocks of uint8 frames (n, h, w) -> uint8."""
    if factor == 1:
        return frames
    n, h, w = frames.shape
    h2, w2 = h // factor, w // factor
    blocks = frames[:, : h2 * factor, : w2 * factor].reshape(n, h2, factor, w2, factor)
    return blocks.mean(axis=(2, 4)).astype(np.uint8)


def collect_demonstrations(
    task: str,
    frames: int,
    *,
    seed: int,
    downsample: int = 2,
    memoryless: bool = False,
    aim_tolerance_deg: float = AIM_TOLERANCE_DEG,
) -> tuple[np.ndarray, np.ndarray]:
    """``frames`` (observation, teacher action) pairs from whole teacher rounds: each frame is the
    one the teacher saw when it chose the action beside it (rendered before the step)."""
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=memoryless, aim_tolerance_deg=aim_tolerance_deg)
    observations, actions = [], []
    round_index = 0
    while len(actions) < frames:
        arena.reset(np.random.default_rng([seed, round_index]))
        round_index += 1
        while not arena.done and len(actions) < frames:
            observations.append(arena.observation())
            action = teacher.act(None)
            actions.append(action)
            arena.step(action)
    return downsample_frames(np.stack(observations), downsample), np.array(actions, dtype=np.int64)


@dataclass
class TrainingCurve:
    """Per epoch: mean cross-entropy and accuracy over the epoch's batches (training set), and
    cross-entropy and accuracy of the network after the epoch on held-out frames (if given)."""

    loss: list[float] = field(default_factory=list)
    accuracy: list[float] = field(default_factory=list)
    held_out_loss: list[float] = field(default_factory=list)
    held_out_accuracy: list[float] = field(default_factory=list)


@torch.no_grad()
def score(model: nn.Module, frames: np.ndarray, actions: np.ndarray, batch: int = 500) -> tuple[float, float]:
    """Cross-entropy and accuracy of ``model`` on (frames, actions)."""
    was_training = model.training
    model.eval()
    x, y = frames_tensor(frames), torch.from_numpy(actions)
    logits = torch.cat([model(x[i : i + batch]) for i in range(0, len(y), batch)])
    model.train(was_training)
    return float(F.cross_entropy(logits, y)), float((logits.argmax(1) == y).float().mean())


def train_classifier(
    model: nn.Module,
    frames: np.ndarray,
    actions: np.ndarray,
    *,
    epochs: int,
    seed: int,
    batch_size: int = 64,
    lr: float = 1e-4,
    held_out: tuple[np.ndarray, np.ndarray] | None = None,
    progress: Callable[[int], None] | None = None,
) -> TrainingCurve:
    """RMSprop on cross-entropy; returns the learning curve. ``progress(epoch)`` after each epoch."""
    generator = torch.Generator().manual_seed(seed)
    optimizer = torch.optim.RMSprop(model.parameters(), lr=lr)
    x_all, y_all = frames_tensor(frames), torch.from_numpy(actions)
    curve = TrainingCurve()
    model.train()
    for epoch in range(epochs):
        order = torch.randperm(len(y_all), generator=generator)
        total = correct = 0.0
        for start in range(0, len(order), batch_size):
            index = order[start : start + batch_size]
            logits = model(x_all[index])
            loss = F.cross_entropy(logits, y_all[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(index)
            correct += float((logits.argmax(1) == y_all[index]).sum())
        curve.loss.append(total / len(order))
        curve.accuracy.append(correct / len(order))
        if held_out is not None:
            loss, accuracy = score(model, *held_out)
            curve.held_out_loss.append(loss)
            curve.held_out_accuracy.append(accuracy)
        if progress is not None:
            progress(epoch + 1)
    model.eval()
    return curve


class CNNPolicy(Policy):
    """Plays the most probable action of a ``ThesisCNN``."""

    name = "cnn"

    def __init__(self, model: ThesisCNN, *, downsample: int = 2) -> None:
        self.model = model
        self.downsample = downsample

    def act_frames(self, frames: np.ndarray) -> np.ndarray:
        probabilities = self.model.probabilities(downsample_frames(frames, self.downsample))
        return probabilities.argmax(axis=1)

    def act(self, observation: np.ndarray) -> int:
        return int(self.act_frames(observation[None])[0])


def _pose(arena: RoomArena) -> tuple[float, float, float]:
    heading = (arena.heading + math.pi) % (2 * math.pi) - math.pi
    return (round(arena.position[0], 6), round(arena.position[1], 6), round(heading, 6))


def evaluate_rooms(
    task: str, decide: Callable[[np.ndarray], np.ndarray], *, rounds: int, seed: int, batch: int = 50
) -> dict:
    """Play ``rounds`` rounds with a deterministic, memoryless ``decide`` (frames -> actions).

    Rounds run side by side so that the network sees one batch per frame. A round whose agent comes
    back to a pose it held before, with nothing in the room changed since, is stopped: such a
    policy repeats itself until the time limit, so the round is counted as the time-out it would
    become (exact, and it saves most of the cost of evaluating turning-in-place policies).
    """
    outcomes: dict[str, int] = {}
    disks = frames_played = 0
    for first in range(0, rounds, batch):
        arenas = []
        for r in range(first, min(rounds, first + batch)):
            arena = RoomArena(task)
            arena.reset(np.random.default_rng([seed, r]))
            arenas.append(arena)
        seen = [{_pose(a)} for a in arenas]
        eaten = [0 for _ in arenas]
        active = list(range(len(arenas)))
        while active:
            frames = np.stack([arenas[i].observation() for i in active])
            actions = decide(frames)
            still = []
            for i, action in zip(active, actions, strict=True):
                arena = arenas[i]
                arena.step(int(action))
                if arena.disks_eaten != eaten[i]:
                    eaten[i] = arena.disks_eaten
                    seen[i].clear()
                pose = _pose(arena)
                if not arena.done and pose in seen[i]:
                    arena.done, arena.outcome = True, Outcome.TIME
                seen[i].add(pose)
                if arena.done:
                    outcomes[arena.outcome] = outcomes.get(arena.outcome, 0) + 1
                    disks += arena.disks_eaten
                    frames_played += arena.frames
                else:
                    still.append(i)
            active = still
    return {
        "rounds": rounds,
        "success": outcomes.get(Outcome.SUCCESS, 0) / rounds,
        "outcomes": outcomes,
        "disks": disks,
        "frames": frames_played,
    }


def evaluate_teacher(
    task: str, *, rounds: int, seed: int, memoryless: bool = False, aim_tolerance_deg: float = AIM_TOLERANCE_DEG
) -> dict:
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=memoryless, aim_tolerance_deg=aim_tolerance_deg)
    outcomes: dict[str, int] = {}
    disks = 0
    for r in range(rounds):
        arena.reset(np.random.default_rng([seed, r]))
        while not arena.done:
            arena.step(teacher.act(None))
        outcomes[arena.outcome] = outcomes.get(arena.outcome, 0) + 1
        disks += arena.disks_eaten
    return {
        "rounds": rounds,
        "success": outcomes.get(Outcome.SUCCESS, 0) / rounds,
        "outcomes": outcomes,
        "disks": disks,
    }
