"""Direct imitation of a room teacher with the thesis's CNN (``networks.ThesisCNN``), and evaluation.

The network is trained with RMSprop on cross-entropy against teacher actions; ``train_classifier``
returns its learning curve (loss and accuracy per epoch, on the training set and on held-out
frames of other rounds).

``downsample`` averages 2x2 (or kxk) pixel blocks before the network; 1 keeps the 120x90 frame.
``history``: the frames the network sees, as offsets back in time: ``(0,)`` is the current frame
alone (the thesis's CNN); ``(0, 3, 6, 9)`` stacks the current frame with those 3, 6 and 9 frames
before it as channels (before a round's first frame, its first frame), a memory of the last second.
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
    """Average ``factor`` x ``factor`` blocks of uint8 frames (..., h, w) -> uint8."""
    if factor == 1:
        return frames
    *lead, h, w = frames.shape
    h2, w2 = h // factor, w // factor
    blocks = frames[..., : h2 * factor, : w2 * factor].reshape(*lead, h2, factor, w2, factor)
    return blocks.mean(axis=(-3, -1)).astype(np.uint8)


def checked_history(history) -> tuple[int, ...]:
    """``history`` as a tuple of distinct offsets >= 0 starting with 0 (the current frame)."""
    offsets = tuple(history)
    if not offsets or offsets[0] != 0 or any(not isinstance(o, int) or o < 0 for o in offsets):
        raise ValueError(f"history must be frame offsets >= 0 starting with 0, got {history!r}")
    if len(set(offsets)) != len(offsets):
        raise ValueError(f"history offsets must be distinct, got {history!r}")
    return offsets


def stack_history(frames: np.ndarray, history: tuple[int, ...]) -> np.ndarray:
    """One round's frames (t, h, w) -> (t, h, w) for ``(0,)``, else (t, k, h, w): channel j of row i
    is frame ``max(0, i - history[j])``."""
    if history == (0,):
        return frames
    index = np.maximum(np.arange(len(frames))[:, None] - np.array(history)[None, :], 0)
    return frames[index]


def collect_demonstrations(
    task: str,
    frames: int,
    *,
    seed: int,
    downsample: int = 2,
    memoryless: bool = False,
    aim_tolerance_deg: float = AIM_TOLERANCE_DEG,
    history: tuple[int, ...] = (0,),
) -> tuple[np.ndarray, np.ndarray]:
    """``frames`` (observation, teacher action) pairs from whole teacher rounds: each frame is the
    one the teacher saw when it chose the action beside it (rendered before the step), with the
    earlier frames of its round that ``history`` asks for."""
    history = checked_history(history)
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=memoryless, aim_tolerance_deg=aim_tolerance_deg)
    rounds, actions = [], []
    round_index = 0
    while len(actions) < frames:
        arena.reset(np.random.default_rng([seed, round_index]))
        round_index += 1
        observations = []
        while not arena.done and len(actions) < frames:
            observations.append(arena.observation())
            action = teacher.act(None)
            actions.append(action)
            arena.step(action)
        rounds.append(stack_history(downsample_frames(np.stack(observations), downsample), history))
    return np.concatenate(rounds), np.array(actions, dtype=np.int64)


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
    """Plays the most probable action of a ``ThesisCNN``; with a ``history`` it keeps the round's
    last frames (``reset`` starts a round)."""

    name = "cnn"

    def __init__(self, model: ThesisCNN, *, downsample: int = 2, history: tuple[int, ...] = (0,)) -> None:
        self.model = model
        self.downsample = downsample
        self.history = checked_history(history)
        self.past: list[np.ndarray] = []

    def act_frames(self, frames: np.ndarray) -> np.ndarray:
        """Actions for frames (n, h, w), or stacks (n, k, h, w) in the order of ``history``."""
        probabilities = self.model.probabilities(downsample_frames(frames, self.downsample))
        return probabilities.argmax(axis=1)

    def reset(self, spec=None, seed=None) -> None:
        super().reset(spec, seed)
        self.past = []

    def act(self, observation: np.ndarray) -> int:
        if self.history == (0,):
            return int(self.act_frames(observation[None])[0])
        self.past = [*self.past[-max(self.history) :], observation]
        stack = np.stack([self.past[max(0, len(self.past) - 1 - o)] for o in self.history])
        return int(self.act_frames(stack[None])[0])


def _pose(arena: RoomArena) -> tuple[float, float, float]:
    heading = (arena.heading + math.pi) % (2 * math.pi) - math.pi
    return (round(arena.position[0], 6), round(arena.position[1], 6), round(heading, 6))


def evaluate_rooms(
    task: str,
    decide: Callable[[np.ndarray], np.ndarray],
    *,
    rounds: int,
    seed: int,
    batch: int = 50,
    history: tuple[int, ...] = (0,),
) -> dict:
    """Play ``rounds`` rounds with a deterministic ``decide`` (frames -> actions) that sees the
    frames ``history`` asks for: (n, h, w), or (n, k, h, w) stacks (``stack_history``).

    Rounds run side by side so that the network sees one batch per frame. A round whose agent comes
    back to the poses it held over the frames the policy sees (one pose without a history), with
    nothing in the room changed since, is stopped: such a policy repeats itself until the time
    limit, so the round is counted as the time-out it would become (exact, and it saves most of the
    cost of evaluating turning-in-place policies).
    """
    history = checked_history(history)
    span = max(history) + 1
    outcomes: dict[str, int] = {}
    disks = frames_played = 0
    for first in range(0, rounds, batch):
        arenas = []
        for r in range(first, min(rounds, first + batch)):
            arena = RoomArena(task)
            arena.reset(np.random.default_rng([seed, r]))
            arenas.append(arena)
        poses = [[_pose(a)] * span for a in arenas]
        seen = [{tuple(p)} for p in poses]
        changed = [-span for _ in arenas]  # the frame count when the room last changed (a disk eaten)
        past: list[list[np.ndarray]] = [[] for _ in arenas]
        eaten = [0 for _ in arenas]
        active = list(range(len(arenas)))
        while active:
            frames = []
            for i in active:
                past[i] = [*past[i][max(0, len(past[i]) + 1 - span) :], arenas[i].observation()]
                frames.append(np.stack([past[i][max(0, len(past[i]) - 1 - o)] for o in history]))
            actions = decide(np.stack(frames) if span > 1 else np.stack(frames)[:, 0])
            still = []
            for i, action in zip(active, actions, strict=True):
                arena = arenas[i]
                arena.step(int(action))
                if arena.disks_eaten != eaten[i]:
                    eaten[i], changed[i] = arena.disks_eaten, arena.frames
                    seen[i].clear()
                poses[i] = [*poses[i][1:], _pose(arena)]
                key = tuple(poses[i])
                # the key stands for the policy's input once all its frames show the room as it is
                if arena.frames - changed[i] >= span - 1:
                    if not arena.done and key in seen[i]:
                        arena.done, arena.outcome = True, Outcome.TIME
                    seen[i].add(key)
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
