"""Nature DQN on single 84x84 frames, with a fixed or an adaptive target-network update.

Network: ``networks.NatureQNetwork``. Replay buffer, epsilon-greedy with epsilon falling linearly
from ``epsilon_start`` to 0.1, Huber loss on the one-step target, one update every ``train_every``
steps.

Target updates: ``fixed`` copies Q into the target network every ``target_period`` environment
steps; ``adaptive`` copies it whenever the training loss falls below ``adaptive_threshold`` (0.02
in the thesis).

Grids have only N*N distinct frames, so the replay buffer stores cell numbers and looks the frames
up; rooms store the (resized) frames themselves. Reward shaping comes in as a function of the
transition (``train_grid(shaping=...)``, e.g. ``shaping.CellPotential.shaping``): DQN does not know
where the extra reward comes from.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from agents.navigation.networks import FRAME, NatureQNetwork, frames_tensor, room_frames
from sim.arenas.grid import GridWorld
from sim.arenas.tasks import RoomArena
from sim.params import ConfigError
from sim.policy import Policy

#: the extra reward of one grid transition: ``(cell, next_cell, terminated, gamma) -> F``
Shaping = Callable[[int, int, bool, float], float]


@dataclass(frozen=True)
class DQNConfig:
    steps: int = 5000  #: environment steps of training
    gamma: float = 0.99
    lr: float = 2.5e-4
    batch_size: int = 32
    buffer_size: int = 50_000
    learning_starts: int = 200
    train_every: int = 4
    epsilon_start: float = 1.0
    epsilon_end: float = 0.1
    epsilon_decay_fraction: float = 0.5  #: share of ``steps`` over which epsilon falls
    target: str = "fixed"  #: "fixed" or "adaptive"
    target_period: int = 500  #: environment steps between copies (fixed)
    adaptive_threshold: float = 0.02  #: copy when the loss falls below this (adaptive)
    seed: int = 0

    def __post_init__(self) -> None:
        if self.target not in ("fixed", "adaptive"):
            raise ConfigError(f"DQNConfig: target must be 'fixed' or 'adaptive', got {self.target!r}")
        for name in ("steps", "batch_size", "buffer_size", "train_every", "target_period", "learning_starts"):
            value, least = getattr(self, name), 0 if name == "learning_starts" else 1
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise ConfigError(f"DQNConfig: {name} must be an integer >= {least}, got {value!r}")
        for name in ("gamma", "epsilon_start", "epsilon_end", "epsilon_decay_fraction", "lr", "adaptive_threshold"):
            value, high = getattr(self, name), math.inf if name in ("lr", "adaptive_threshold") else 1.0
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= high:
                raise ConfigError(f"DQNConfig: {name} must be a number in [0, {high:g}], got {value!r}")

    def epsilon(self, step: int) -> float:
        decay = max(1, int(self.epsilon_decay_fraction * self.steps))
        fraction = min(1.0, step / decay)
        return self.epsilon_start + fraction * (self.epsilon_end - self.epsilon_start)


class Learner:
    """Q, its target network, the optimiser and the target-update rule."""

    def __init__(self, actions: int, cfg: DQNConfig) -> None:
        torch.manual_seed(cfg.seed)
        self.cfg = cfg
        self.q = NatureQNetwork(actions)
        self.target = copy.deepcopy(self.q)
        self.optimizer = torch.optim.Adam(self.q.parameters(), lr=cfg.lr)
        self.target_updates = 0
        self.losses: list[float] = []

    def greedy(self, x: torch.Tensor) -> np.ndarray:
        with torch.no_grad():
            return self.q(x).argmax(dim=1).numpy()

    def update(self, x, actions, rewards, x_next, terminated) -> float:
        with torch.no_grad():
            # Terminal transitions do not bootstrap; truncated ones (time limits) are stored as
            # non-terminal, since the state itself is not an end.
            best_next = self.target(x_next).max(dim=1).values
            y = rewards + self.cfg.gamma * (1.0 - terminated) * best_next
        q = self.q(x).gather(1, actions[:, None]).squeeze(1)
        loss = F.smooth_l1_loss(q, y)
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()
        value = loss.item()
        self.losses.append(value)
        if self.cfg.target == "adaptive" and value < self.cfg.adaptive_threshold:
            self.sync()
        return value

    def step_done(self, step: int) -> None:
        if self.cfg.target == "fixed" and step % self.cfg.target_period == 0:
            self.sync()

    def sync(self) -> None:
        self.target.load_state_dict(self.q.state_dict())
        self.target_updates += 1


def train_grid(
    size: int,
    cfg: DQNConfig,
    *,
    epoch_steps: int,
    shaping: Shaping | None = None,
) -> dict:
    """DQN on an N x N grid. After every ``epoch_steps`` training steps one greedy test round is
    played from the start cell; the score after each epoch is the number of successful test
    rounds so far (the thesis's measure). ``shaping`` adds its term to every transition's reward."""
    rng = np.random.default_rng(cfg.seed)
    world = GridWorld(size)
    images = frames_tensor(np.stack([world.cell_image(c) for c in range(1, world.cells + 1)]))
    learner = Learner(4, cfg)
    capacity = min(cfg.buffer_size, cfg.steps)
    cells = np.zeros(capacity, np.int64)
    next_cells = np.zeros(capacity, np.int64)
    actions = np.zeros(capacity, np.int64)
    rewards = np.zeros(capacity, np.float32)
    terminals = np.zeros(capacity, np.float32)
    scores, successes = [], 0
    world.reset()
    for step in range(1, cfg.steps + 1):
        cell = world.cell
        if rng.random() < cfg.epsilon(step):
            action = int(rng.integers(4))
        else:
            action = int(learner.greedy(images[cell - 1 : cell])[0])
        reward, terminated, truncated = world.step(action)
        if shaping is not None:
            reward += shaping(cell, world.cell, terminated, cfg.gamma)
        i = (step - 1) % capacity
        cells[i], next_cells[i], actions[i], rewards[i], terminals[i] = cell, world.cell, action, reward, terminated
        if terminated or truncated:
            world.reset()
        if step >= cfg.learning_starts and step % cfg.train_every == 0:
            index = rng.integers(min(step, capacity), size=cfg.batch_size)
            learner.update(
                images[cells[index] - 1],
                torch.from_numpy(actions[index]),
                torch.from_numpy(rewards[index]),
                images[next_cells[index] - 1],
                torch.from_numpy(terminals[index]),
            )
        learner.step_done(step)
        if step % epoch_steps == 0:
            successes += grid_test(world.size, learner, images)
            scores.append(successes)
            world.reset()
    return {
        "scores": scores,
        "target_updates": learner.target_updates,
        "final_loss": float(np.mean(learner.losses[-50:])) if learner.losses else None,
    }


def grid_test(size: int, learner: Learner, images: torch.Tensor) -> bool:
    """One greedy round from the start cell. The greedy policy depends on the cell alone, so a
    cell visited twice means a loop that can only end at the step limit: counted as a failure."""
    world = GridWorld(size)
    with torch.no_grad():
        greedy = learner.q(images).argmax(dim=1).numpy()
    seen = {world.cell}
    while not world.done:
        _, terminated, _ = world.step(int(greedy[world.cell - 1]))
        if terminated:
            return True
        if world.cell in seen:
            return False
        seen.add(world.cell)
    return False


def train_room(task: str, cfg: DQNConfig, *, actions: int = 3) -> Learner:
    """DQN in a room task on 84x84 resized frames, over the three actions the teacher uses."""
    rng = np.random.default_rng(cfg.seed)
    arena = RoomArena(task)
    learner = Learner(actions, cfg)
    capacity = min(cfg.buffer_size, cfg.steps)
    frames = np.zeros((capacity, FRAME, FRAME), np.uint8)
    next_frames = np.zeros((capacity, FRAME, FRAME), np.uint8)
    chosen = np.zeros(capacity, np.int64)
    rewards = np.zeros(capacity, np.float32)
    terminals = np.zeros(capacity, np.float32)
    round_index = 0
    arena.reset(np.random.default_rng([cfg.seed, round_index]))
    frame = room_frames(arena.observation()[None])[0]
    for step in range(1, cfg.steps + 1):
        if rng.random() < cfg.epsilon(step):
            action = int(rng.integers(actions))
        else:
            action = int(learner.greedy(frames_tensor(frame[None]))[0])
        reward, terminated, truncated = arena.step(action)
        next_frame = room_frames(arena.observation()[None])[0]
        i = (step - 1) % capacity
        frames[i], next_frames[i], chosen[i], rewards[i], terminals[i] = frame, next_frame, action, reward, terminated
        frame = next_frame
        if terminated or truncated:
            round_index += 1
            arena.reset(np.random.default_rng([cfg.seed, round_index]))
            frame = room_frames(arena.observation()[None])[0]
        if step >= cfg.learning_starts and step % cfg.train_every == 0:
            index = rng.integers(min(step, capacity), size=cfg.batch_size)
            learner.update(
                frames_tensor(frames[index]),
                torch.from_numpy(chosen[index]),
                torch.from_numpy(rewards[index]),
                frames_tensor(next_frames[index]),
                torch.from_numpy(terminals[index]),
            )
        learner.step_done(step)
    return learner


def room_decider(learner: Learner) -> Callable[[np.ndarray], np.ndarray]:
    """Greedy actions for a batch of 120x90 frames (for ``cnn.evaluate_rooms``)."""
    return lambda frames: learner.greedy(frames_tensor(room_frames(frames)))


class DQNPolicy(Policy):
    """The greedy policy of a trained Q network, for grid frames (84x84) or room frames (90x120)."""

    name = "dqn"

    def __init__(self, q: NatureQNetwork) -> None:
        self.q = q

    def act(self, observation: np.ndarray) -> int:
        frame = np.asarray(observation, dtype=np.uint8)
        if frame.shape != (FRAME, FRAME):
            frame = room_frames(frame[None])[0]
        with torch.no_grad():
            return int(self.q(frames_tensor(frame[None])).argmax(dim=1)[0])
