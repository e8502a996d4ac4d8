"""The thesis's navigation experiments on Touchline's arenas: the pipeline.

Runs, in order: direct imitation with the thesis CNN on the four room tasks (and the teachers on
the same rounds), active imitation on follow the line, DQN on the rooms, and DQN on the 5/15/30
grids with fixed and adaptive target updates and with and without reward shaping. The defaults are
sized for about 15 minutes on one CPU core. ``run`` keeps every number in
``docs/results/navigation/results.json``, from which ``agents.navigation.page`` writes
docs/results/navigation.md and its plots; ``touchline reproduce navigation`` does both.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from agents.navigation.active import QueryLog, play_with_queries
from agents.navigation.cnn import (
    CNNPolicy,
    collect_demonstrations,
    downsample_frames,
    evaluate_rooms,
    evaluate_teacher,
    train_classifier,
)
from agents.navigation.dqn import DQNConfig, room_decider, train_grid, train_room
from agents.navigation.networks import ThesisCNN
from agents.navigation.shaping import CellPotential, fit_potential, teacher_trajectories
from sim.arenas.grid import GridWorld
from sim.arenas.tasks import RoomArena
from teachers.navigation import RoomTeacher

ROOM_TASKS = ("flag", "object", "line", "disks")


@dataclass(frozen=True)
class Config:
    """The budget of the run (the thesis's sizes in the help texts); every field is a flag of
    ``touchline reproduce navigation``."""

    out: str = field(default="docs/results/navigation.md", metadata={"help": "the results page to write"})
    seed: int = field(default=1, metadata={"help": "base seed of every run"})
    demo_frames: int = field(default=4000, metadata={"help": "teacher frames per room task (thesis: 20,000)"})
    cnn_epochs: int = field(default=5, metadata={"help": "training epochs of the CNN"})
    cnn_lr: float = field(default=2e-4, metadata={"help": "RMSprop learning rate of the CNN"})
    downsample: int = field(default=2, metadata={"help": "frames are averaged in k x k blocks before the CNN"})
    eval_rounds: int = field(default=100, metadata={"help": "evaluation rounds per room task (thesis: 1000)"})
    active_iterations: int = field(default=3, metadata={"help": "play-query-retrain iterations"})
    active_rounds: int = field(default=3, metadata={"help": "rounds played per active iteration"})
    active_threshold: float = field(default=0.8, metadata={"help": "entropy (nats) above which the teacher is asked"})
    active_epochs: int = field(default=2, metadata={"help": "retraining epochs per active iteration"})
    room_dqn_steps: int = field(default=1500, metadata={"help": "DQN training steps per room task"})
    room_dqn_eval_rounds: int = field(default=50, metadata={"help": "DQN evaluation rounds per room task"})
    grid_sizes: tuple[int, ...] = field(default=(5, 15, 30), metadata={"help": "grid sizes"})
    grid_steps: tuple[int, ...] = field(default=(2000, 1500, 1500), metadata={"help": "DQN steps per grid size"})
    grid_epoch_steps: int = field(default=50, metadata={"help": "training steps between greedy test rounds"})
    grid_periods: tuple[int, ...] = field(default=(10000, 2500, 500, 100), metadata={"help": "fixed target periods"})
    shaping_trajectories: int = field(default=5, metadata={"help": "teacher trajectories for the potential"})
    shaping_updates: int = field(default=300, metadata={"help": "regression updates of the potential network"})


class Clock:
    """Wall and CPU seconds of each part (the machine is shared, so CPU time is the budget)."""

    def __init__(self) -> None:
        self.sections: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self._start = time.perf_counter()
        self._cpu = time.process_time()

    def lap(self, name: str) -> None:
        now, cpu = time.perf_counter(), time.process_time()
        self.sections[name] = now - self._start
        self.cpu[name] = cpu - self._cpu
        self._start, self._cpu = now, cpu
        print(f"[{name}] {self.sections[name]:.0f} s wall, {self.cpu[name]:.0f} s CPU", flush=True)


# -- experiments -------------------------------------------------------------------------------------
def imitation(cfg: Config, clock: Clock) -> dict:
    results = {}
    h, w = 90 // cfg.downsample, 120 // cfg.downsample
    for i, task in enumerate(ROOM_TASKS):
        frames, actions = collect_demonstrations(
            task, cfg.demo_frames, seed=cfg.seed * 100 + i, downsample=cfg.downsample
        )
        torch.manual_seed(cfg.seed + i)
        model = ThesisCNN(h, w)
        losses = train_classifier(model, frames, actions, epochs=cfg.cnn_epochs, seed=cfg.seed + i, lr=cfg.cnn_lr)
        policy = CNNPolicy(model, downsample=cfg.downsample)
        eval_seed = 10_000 + cfg.seed * 100 + i
        agent = evaluate_rooms(task, policy.act_frames, rounds=cfg.eval_rounds, seed=eval_seed)
        teacher = evaluate_teacher(task, rounds=cfg.eval_rounds, seed=eval_seed)
        results[task] = {
            "agent": agent,
            "teacher": teacher,
            "losses": losses,
            "model": model,
            "data": (frames, actions),
        }
        print(
            f"  imitation {task}: agent {agent['success']:.2f} disks {agent['disks']}, teacher {teacher['success']:.2f}"
        )
        clock.lap(f"imitation {task}")
    return results


def active_imitation(cfg: Config, clock: Clock, start: dict) -> dict:
    """Active imitation on follow the line, starting from the direct-imitation network and its
    teacher frames: the queried frames come on top of those."""
    task = "line"
    model = copy.deepcopy(start["model"])
    frames, actions = start["data"]
    policy = CNNPolicy(model, downsample=cfg.downsample)
    eval_seed = 10_000 + cfg.seed * 100 + ROOM_TASKS.index(task)  # the direct-imitation rounds
    history = [{"queries": 0, "samples": len(actions), "success": start["agent"]["success"], "played": 0}]
    total_queries = played = 0
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=True)

    def probabilities(frame):
        return model.probabilities(downsample_frames(frame[None], cfg.downsample))[0]

    for iteration in range(cfg.active_iterations):
        log = QueryLog()
        for r in range(cfg.active_rounds):
            arena.reset(np.random.default_rng([cfg.seed, 30_000 + iteration * 1000 + r]))
            play_with_queries(arena, probabilities, teacher, threshold=cfg.active_threshold, log=log)
        played += log.steps
        total_queries += log.queries
        if log.queries:
            frames = np.concatenate([frames, downsample_frames(np.stack(log.frames), cfg.downsample)])
            actions = np.concatenate([actions, np.array(log.actions)])
            train_classifier(
                model, frames, actions, epochs=cfg.active_epochs, seed=cfg.seed + 60 + iteration, lr=cfg.cnn_lr
            )
        success = evaluate_rooms(task, policy.act_frames, rounds=cfg.eval_rounds, seed=eval_seed)["success"]
        history.append({"queries": total_queries, "samples": len(actions), "success": success, "played": played})
        print(f"  active iteration {iteration + 1}: {log.queries} queries of {log.steps} frames, success {success:.2f}")
    clock.lap("active imitation")
    return {"history": history}


def room_dqn(cfg: Config, clock: Clock) -> dict:
    results = {}
    for i, task in enumerate(ROOM_TASKS):
        learner = train_room(task, DQNConfig(steps=cfg.room_dqn_steps, seed=cfg.seed + 70 + i, target_period=500))
        results[task] = evaluate_rooms(
            task, room_decider(learner), rounds=cfg.room_dqn_eval_rounds, seed=10_000 + cfg.seed * 100 + i
        )
        print(f"  dqn {task}: {results[task]['success']:.2f} disks {results[task]['disks']}")
    clock.lap("room dqn")
    return results


def grid_experiments(cfg: Config, clock: Clock) -> dict:
    results: dict = {}
    for size, steps in zip(cfg.grid_sizes, cfg.grid_steps, strict=True):
        runs: dict[str, dict] = {}
        base = {"steps": steps, "seed": cfg.seed + size}
        long_periods = [p for p in cfg.grid_periods if p >= steps]
        if long_periods:  # every such period never copies within the run: one run stands for them all
            label = "fixed " + "/".join(str(p) for p in long_periods) + " (no copy in budget)"
            runs[label] = train_grid(
                size, DQNConfig(**base, target_period=max(long_periods)), epoch_steps=cfg.grid_epoch_steps
            )
        for period in [p for p in cfg.grid_periods if p < steps]:
            runs[f"fixed {period}"] = train_grid(
                size, DQNConfig(**base, target_period=period), epoch_steps=cfg.grid_epoch_steps
            )
        runs["adaptive 0.02"] = train_grid(size, DQNConfig(**base, target="adaptive"), epoch_steps=cfg.grid_epoch_steps)
        world = GridWorld(size)
        demo_frames, demo_targets = teacher_trajectories(world, cfg.shaping_trajectories, seed=cfg.seed + size)
        potential = CellPotential(
            fit_potential(demo_frames, demo_targets, updates=cfg.shaping_updates, seed=cfg.seed + size), GridWorld(size)
        )
        shaping_period = min(cfg.grid_periods)
        shaping = {
            "plain, epsilon 1.0": runs[f"fixed {shaping_period}"] if f"fixed {shaping_period}" in runs else None,
            "shaped, epsilon 1.0": train_grid(
                size,
                DQNConfig(**base, target_period=shaping_period),
                epoch_steps=cfg.grid_epoch_steps,
                shaping=potential.shaping,
            ),
            "plain, epsilon 0.4": train_grid(
                size,
                DQNConfig(**base, target_period=shaping_period, epsilon_start=0.4),
                epoch_steps=cfg.grid_epoch_steps,
            ),
            "shaped, epsilon 0.4": train_grid(
                size,
                DQNConfig(**base, target_period=shaping_period, epsilon_start=0.4),
                epoch_steps=cfg.grid_epoch_steps,
                shaping=potential.shaping,
            ),
        }
        results[size] = {
            "runs": runs,
            "shaping": shaping,
            "shaping_period": shaping_period,
            "potential": potential.values.tolist(),
            "demo_frames": len(demo_frames),
        }
        summary = ", ".join(f"{k}: {v['scores'][-1]}" for k, v in {**runs, **shaping}.items())
        print(f"  grid {size}x{size}: {summary}")
        clock.lap(f"grid {size}")
    return results


def results_path(cfg: Config) -> Path:
    """Where ``run`` keeps its results: ``navigation/results.json`` beside the page."""
    return Path(cfg.out).parent / "navigation" / "results.json"


def run(cfg: Config) -> dict:
    """Every experiment; returns the results (JSON types only) and writes them to ``results_path(cfg)``."""
    torch.set_num_threads(1)
    clock = Clock()
    imit = imitation(cfg, clock)
    active = active_imitation(cfg, clock, imit["line"])
    dqn = room_dqn(cfg, clock)
    grids = grid_experiments(cfg, clock)
    raw = {
        "config": dataclasses.asdict(cfg),
        "imitation": {t: {k: v for k, v in r.items() if k not in ("model", "data")} for t, r in imit.items()},
        "active": active,
        "room_dqn": dqn,
        "grids": {str(k): v for k, v in grids.items()},
        "seconds": clock.sections,
        "cpu_seconds": clock.cpu,
    }
    path = results_path(cfg)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(raw, indent=1, default=float))
    print(f"wrote {path}")
    return json.loads(path.read_text())


__all__ = ["Config", "ROOM_TASKS", "results_path", "run"]
