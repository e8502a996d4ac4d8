"""Reward shaping from demonstrations (potential-based).

A potential network P(s, a) (the Nature DQN architecture) is fitted by regression on one-hot
teacher actions from a few teacher trajectories. The shaping term is

    F(s, s') = gamma * max_a' P(s', a') - max_a P(s, a)

added to the reward of every transition, with the potential of a terminal state taken as 0. This is
Ng, Harada and Russell's potential-based shaping, which leaves the optimal policy unchanged. (The
thesis adds F only to non-terminal targets, which amounts to a different potential on the terminal
step and is not guaranteed to keep the optimal policy; tests/test_nav_agents.py checks ours
exactly on a small grid.)
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from agents.navigation.networks import NatureQNetwork, frames_tensor
from sim.arenas.grid import GridWorld
from teachers.navigation import GridTeacher


def shaping_term(potential: np.ndarray, next_potential: np.ndarray, terminated: np.ndarray, gamma: float):
    """F = gamma * Phi(s') * (1 - terminated) - Phi(s), elementwise."""
    return gamma * next_potential * (1.0 - terminated.astype(np.float64)) - potential


def teacher_trajectories(world: GridWorld, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Frames and one-hot teacher actions of ``count`` teacher rounds from random start cells."""
    rng = np.random.default_rng(seed)
    teacher = GridTeacher(world)
    frames, actions = [], []
    target = world.target_cell
    for _ in range(count):
        start = int(rng.integers(1, world.cells + 1))
        while start == target:
            start = int(rng.integers(1, world.cells + 1))
        world.reset(start=start)
        while not world.done:
            frames.append(world.observation())
            action = teacher.act(None)
            actions.append(action)
            world.step(action)
    one_hot = np.eye(4, dtype=np.float32)[actions]
    return np.stack(frames), one_hot


def fit_potential(frames: np.ndarray, targets: np.ndarray, *, updates: int, seed: int) -> NatureQNetwork:
    """Regress P(s, .) on one-hot teacher actions (MSE, Adam)."""
    torch.manual_seed(seed)
    model = NatureQNetwork(targets.shape[1])
    optimizer = torch.optim.Adam(model.parameters(), lr=2.5e-4)
    x, y = frames_tensor(frames), torch.from_numpy(targets)
    generator = torch.Generator().manual_seed(seed)
    for _ in range(updates):
        index = torch.randint(len(y), (min(32, len(y)),), generator=generator)
        loss = F.mse_loss(model(x[index]), y[index])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    model.eval()
    return model


class CellPotential:
    """Phi(s) = max_a P(s, a), computed once for every cell of a grid (there are only N*N frames)."""

    def __init__(self, model: NatureQNetwork, world: GridWorld) -> None:
        frames = np.stack([world.cell_image(c) for c in range(1, world.cells + 1)])
        with torch.no_grad():
            self.values = model(frames_tensor(frames)).max(dim=1).values.numpy().astype(np.float64)

    def __call__(self, cells: np.ndarray) -> np.ndarray:
        return self.values[np.asarray(cells) - 1]

    def shaping(self, cell: int, next_cell: int, terminated: bool, gamma: float) -> float:
        """F of one transition: what ``dqn.train_grid(shaping=potential.shaping)`` adds to its reward."""
        return float(shaping_term(self(cell), self(next_cell), np.array(terminated), gamma))
