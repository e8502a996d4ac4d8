"""The thesis's navigation experiments on Touchline's arenas: the pipeline.

Runs, in order: the aliasing measurements of the flag and line teachers and the frames of every task that
show none of its items (``diagnostics``), direct imitation
with the thesis CNN on the four room tasks (and the teachers on the same rounds), the same on reach
the flag with the teacher used before (oracle, 1.5 degrees) for comparison, active imitation on
follow the line, DQN on the rooms, and DQN on the 5/15/30 grids with fixed and adaptive target
updates and with and without reward shaping.

Each part is kept under ``work_dir`` when it ends (its results, and the networks later parts
start from), with the settings it depends on: an interrupted run started again skips the parts
already done with the same values of those settings. A progress bar on stderr counts the parts and the epochs.
``run`` keeps every number in ``docs/results/navigation/results.json``, from which
``agents.navigation.page`` writes docs/results/navigation.md and its plots;
``touchline reproduce navigation`` does both.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from agents.navigation.active import QueryLog, play_with_queries
from agents.navigation.cnn import (
    CNNPolicy,
    collect_demonstrations,
    downsample_frames,
    evaluate_rooms,
    evaluate_teacher,
    train_classifier,
)
from agents.navigation.diagnostics import flag_column_bound, item_visibility, line_blind_frames
from agents.navigation.dqn import DQNConfig, room_decider, train_grid, train_room
from agents.navigation.networks import ThesisCNN
from agents.navigation.shaping import CellPotential, fit_potential, teacher_trajectories
from sim.arenas.grid import GridWorld
from sim.arenas.tasks import RoomArena
from teachers.navigation import AIM_TOLERANCE_DEG, RoomTeacher

ROOM_TASKS = ("flag", "object", "line", "disks")
DEMO_TEACHERS = ("memoryless", "oracle")
OLD_TEACHER = {"memoryless": False, "aim_tolerance_deg": 1.5}  #: the flag teacher of the first runs
#: the settings each part depends on (a part is rerun only when one of them changes)
CNN_FIELDS = ("seed", "demo_frames", "held_out_frames", "downsample", "cnn_epochs", "cnn_lr", "eval_rounds")
IMITATION_FIELDS = (*CNN_FIELDS, "demo_teacher", "aim_tolerance_deg")
ACTIVE_FIELDS = (*IMITATION_FIELDS, "active_iterations", "active_rounds", "active_threshold", "active_epochs")
ALIASING_FIELDS = ("seed", "aliasing_rounds", "aim_tolerance_deg", "downsample")
ROOM_DQN_FIELDS = ("seed", "room_dqn_steps", "room_dqn_eval_rounds")
GRID_FIELDS = ("seed", "grid_sizes", "grid_steps", "grid_epoch_steps", "grid_periods", "shaping_trajectories")
GRID_FIELDS = (*GRID_FIELDS, "shaping_updates")


@dataclass(frozen=True)
class Config:
    """The budget of the run (the thesis's sizes in the help texts); every field is a flag of
    ``touchline reproduce navigation``."""

    out: str = field(default="docs/results/navigation.md", metadata={"help": "the results page to write"})
    work_dir: str = field(
        default="runs/navigation", metadata={"help": "finished parts and networks (a rerun resumes from them)"}
    )
    seed: int = field(default=1, metadata={"help": "base seed of every run"})
    demo_frames: int = field(default=4000, metadata={"help": "teacher frames per room task (thesis: 20,000)"})
    demo_teacher: str = field(
        default="memoryless",
        metadata={"help": "teacher of the demonstrations: memoryless (acts on what is in view) or oracle"},
    )
    aim_tolerance_deg: float = field(
        default=AIM_TOLERANCE_DEG, metadata={"help": "bearing (degrees) within which the teacher walks"}
    )
    held_out_frames: int = field(default=1000, metadata={"help": "teacher frames of other rounds, for the curves"})
    compare_old_teacher: bool = field(
        default=True, metadata={"help": "also train reach the flag on the first runs' teacher (oracle, 1.5 deg)"}
    )
    aliasing_rounds: int = field(default=200, metadata={"help": "teacher rounds of the aliasing measurement"})
    dqn: bool = field(default=True, metadata={"help": "also run DQN on the rooms and the grids"})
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

    def __post_init__(self) -> None:
        if self.demo_teacher not in DEMO_TEACHERS:
            raise ValueError(f"demo_teacher must be one of {', '.join(DEMO_TEACHERS)}, got {self.demo_teacher!r}")
        for name in ("demo_frames", "held_out_frames", "cnn_epochs", "eval_rounds", "downsample"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")


class Parts:
    """Runs the parts of a run, or loads those finished before with the same settings, and keeps
    the wall and CPU seconds of each (the machine is shared, so CPU time is the budget)."""

    def __init__(self, cfg: Config, total: int) -> None:
        self.directory = Path(cfg.work_dir)
        self.settings = {k: v for k, v in dataclasses.asdict(cfg).items() if k not in ("out", "work_dir")}
        self.sections: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self.bar = tqdm(total=total, desc="navigation", unit="part", file=sys.stderr, dynamic_ncols=True)

    def path(self, name: str, suffix: str = ".json") -> Path:
        return self.directory / (name.replace(" ", "_").replace(",", "").replace(".", "_") + suffix)

    def run(self, name: str, work: Callable[[], dict], *, fields: tuple[str, ...], files: tuple[str, ...] = ()) -> dict:
        """``work()``'s results (JSON types), from the cache when the part ran with the same values of
        the settings ``fields`` and left its ``files`` (suffixes of ``path(name)``, written by ``work``)."""
        path = self.path(name)
        self.bar.set_description(name)
        settings = json.loads(json.dumps({f: self.settings[f] for f in fields}))
        if path.exists() and all(self.path(name, f).exists() for f in files):
            stored = json.loads(path.read_text())
            if all(f in stored["settings"] and stored["settings"][f] == v for f, v in settings.items()):
                self._done(name, stored["seconds"], stored["cpu_seconds"], cached=True)
                return stored["results"]
        start, cpu = time.perf_counter(), time.process_time()
        results = json.loads(json.dumps(work(), default=float))
        seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu
        self.directory.mkdir(parents=True, exist_ok=True)
        stored = {"settings": settings, "seconds": seconds, "cpu_seconds": cpu_seconds, "results": results}
        path.write_text(json.dumps(stored))
        self._done(name, seconds, cpu_seconds, cached=False)
        return results

    def epoch(self, name: str, total: int) -> Callable[[int], None]:
        return lambda epoch: self.bar.set_postfix_str(f"{name}: epoch {epoch}/{total}")

    def _done(self, name: str, seconds: float, cpu_seconds: float, *, cached: bool) -> None:
        self.sections[name], self.cpu[name] = seconds, cpu_seconds
        self.bar.set_postfix_str("")
        self.bar.write(f"[{name}] {seconds:.0f} s wall, {cpu_seconds:.0f} s CPU" + (" (done before)" if cached else ""))
        self.bar.update(1)


# -- experiments -------------------------------------------------------------------------------------
def aliasing(cfg: Config) -> dict:
    """The flag teacher's action against the flag's column, for the old and the current teacher."""
    rows = []
    for memoryless in (False, True):
        for tolerance in sorted({OLD_TEACHER["aim_tolerance_deg"], cfg.aim_tolerance_deg}):
            for downsample in sorted({1, cfg.downsample}):
                bound = flag_column_bound(
                    memoryless=memoryless,
                    aim_tolerance_deg=tolerance,
                    downsample=downsample,
                    rounds=cfg.aliasing_rounds,
                    seed=cfg.seed + 500,
                )
                rows.append(
                    {"memoryless": memoryless, "aim_tolerance_deg": tolerance, "downsample": downsample, **bound}
                )
    return {"rows": rows}


def visibility(cfg: Config) -> dict:
    """For every room task and both teachers: the frames that show none of the task's items, and the
    teacher's actions there (``diagnostics.item_visibility``); fewer rounds on the long tasks."""
    rows = []
    for i, task in enumerate(ROOM_TASKS):
        rounds = max(1, cfg.aliasing_rounds // (5 if task in ("flag", "object") else 20))
        for memoryless in (True, False):
            found = item_visibility(
                task,
                memoryless=memoryless,
                aim_tolerance_deg=cfg.aim_tolerance_deg,
                downsample=cfg.downsample,
                rounds=rounds,
                seed=cfg.seed + 510 + i,
            )
            rows.append(
                {
                    "task": task,
                    "memoryless": memoryless,
                    "aim_tolerance_deg": cfg.aim_tolerance_deg,
                    "rounds": rounds,
                    **found,
                }
            )
    return {"rows": rows}


def imitate(
    cfg: Config,
    parts: Parts,
    task: str,
    index: int,
    *,
    memoryless: bool,
    tolerance: float,
    name: str,
    fields: tuple[str, ...] = IMITATION_FIELDS,
):
    """Direct imitation of one task: teacher frames, the CNN and its curve, CNN and teacher rounds."""
    teacher = {"memoryless": memoryless, "aim_tolerance_deg": tolerance}

    def work() -> dict:
        frames, actions = collect_demonstrations(
            task, cfg.demo_frames, seed=cfg.seed * 100 + index, downsample=cfg.downsample, **teacher
        )
        held_out = collect_demonstrations(
            task, cfg.held_out_frames, seed=cfg.seed * 100 + 50 + index, downsample=cfg.downsample, **teacher
        )
        torch.manual_seed(cfg.seed + index)
        model = ThesisCNN(90 // cfg.downsample, 120 // cfg.downsample)
        curve = train_classifier(
            model,
            frames,
            actions,
            epochs=cfg.cnn_epochs,
            seed=cfg.seed + index,
            lr=cfg.cnn_lr,
            held_out=held_out,
            progress=parts.epoch(name, cfg.cnn_epochs),
        )
        torch.save(model.state_dict(), parts.path(name, ".pt"))
        policy = CNNPolicy(model, downsample=cfg.downsample)
        eval_seed = 10_000 + cfg.seed * 100 + index
        agent = evaluate_rooms(task, policy.act_frames, rounds=cfg.eval_rounds, seed=eval_seed)
        teacher_rounds = evaluate_teacher(task, rounds=cfg.eval_rounds, seed=eval_seed, **teacher)
        parts.bar.write(
            f"  {name}: agent {agent['success']:.2f} disks {agent['disks']}, teacher {teacher_rounds['success']:.2f}"
        )
        return {
            "agent": agent,
            "teacher": teacher_rounds,
            "teacher_settings": teacher,
            "curve": dataclasses.asdict(curve),
            "class_balance": np.bincount(actions, minlength=3).tolist(),
        }

    return parts.run(name, work, fields=fields, files=(".pt",))


def imitation(cfg: Config, parts: Parts) -> dict:
    memoryless = cfg.demo_teacher == "memoryless"
    return {
        task: imitate(
            cfg, parts, task, i, memoryless=memoryless, tolerance=cfg.aim_tolerance_deg, name=f"imitation {task}"
        )
        for i, task in enumerate(ROOM_TASKS)
    }


def old_teacher(cfg: Config, parts: Parts) -> dict:
    """Reach the flag with the first runs' teacher, at the same budget and seeds."""
    return imitate(
        cfg,
        parts,
        "flag",
        0,
        memoryless=OLD_TEACHER["memoryless"],
        tolerance=OLD_TEACHER["aim_tolerance_deg"],
        name="imitation flag, old teacher",
        fields=CNN_FIELDS,
    )


def active_imitation(cfg: Config, parts: Parts, start: dict) -> dict:
    """Active imitation on follow the line, starting from the direct-imitation network and its
    teacher frames: the queried frames come on top of those."""
    task = "line"
    index = ROOM_TASKS.index(task)
    model = ThesisCNN(90 // cfg.downsample, 120 // cfg.downsample)
    model.load_state_dict(torch.load(parts.path(f"imitation {task}", ".pt")))
    model.eval()
    frames, actions = collect_demonstrations(
        task,
        cfg.demo_frames,
        seed=cfg.seed * 100 + index,
        downsample=cfg.downsample,
        memoryless=cfg.demo_teacher == "memoryless",
        aim_tolerance_deg=cfg.aim_tolerance_deg,
    )
    policy = CNNPolicy(model, downsample=cfg.downsample)
    eval_seed = 10_000 + cfg.seed * 100 + index  # the direct-imitation rounds
    history = [{"queries": 0, "samples": len(actions), "success": start["agent"]["success"], "played": 0}]
    total_queries = played = 0
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=True, aim_tolerance_deg=cfg.aim_tolerance_deg)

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
        parts.bar.write(
            f"  active iteration {iteration + 1}: {log.queries} queries of {log.steps} frames, success {success:.2f}"
        )
    return {"history": history}


def room_dqn(cfg: Config) -> dict:
    results = {}
    for i, task in enumerate(ROOM_TASKS):
        learner = train_room(task, DQNConfig(steps=cfg.room_dqn_steps, seed=cfg.seed + 70 + i, target_period=500))
        results[task] = evaluate_rooms(
            task, room_decider(learner), rounds=cfg.room_dqn_eval_rounds, seed=10_000 + cfg.seed * 100 + i
        )
    return results


def grid_experiment(cfg: Config, size: int, steps: int) -> dict:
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
    return {
        "runs": runs,
        "shaping": shaping,
        "shaping_period": shaping_period,
        "potential": potential.values.tolist(),
        "demo_frames": len(demo_frames),
    }


def results_path(cfg: Config) -> Path:
    """Where ``run`` keeps its results: ``navigation/results.json`` beside the page."""
    return Path(cfg.out).parent / "navigation" / "results.json"


def run(cfg: Config) -> dict:
    """Every experiment (resuming from ``work_dir``); returns the results (JSON types only) and
    writes them to ``results_path(cfg)``."""
    torch.set_num_threads(1)
    parts = Parts(cfg, total=4 + len(ROOM_TASKS) + cfg.compare_old_teacher + cfg.dqn * (1 + len(cfg.grid_sizes)))
    alias = parts.run("aliasing", lambda: aliasing(cfg), fields=ALIASING_FIELDS)
    line_blind = parts.run(
        "aliasing line",
        lambda: line_blind_frames(
            rounds=max(1, cfg.aliasing_rounds // 10), seed=cfg.seed + 501, aim_tolerance_deg=cfg.aim_tolerance_deg
        ),
        fields=ALIASING_FIELDS,
    )
    visible = parts.run("aliasing items", lambda: visibility(cfg), fields=ALIASING_FIELDS)
    imit = imitation(cfg, parts)
    old = old_teacher(cfg, parts) if cfg.compare_old_teacher else None
    active = parts.run("active imitation", lambda: active_imitation(cfg, parts, imit["line"]), fields=ACTIVE_FIELDS)
    dqn = parts.run("room dqn", lambda: room_dqn(cfg), fields=ROOM_DQN_FIELDS) if cfg.dqn else None
    grids = {
        str(size): parts.run(
            f"grid {size}", lambda size=size, steps=steps: grid_experiment(cfg, size, steps), fields=GRID_FIELDS
        )
        for size, steps in zip(cfg.grid_sizes, cfg.grid_steps, strict=True)
        if cfg.dqn
    }
    parts.bar.close()
    raw = {
        "config": dataclasses.asdict(cfg),
        "aliasing": alias,
        "line_blind": line_blind,
        "visibility": visible,
        "imitation": imit,
        "old_teacher": old,
        "active": active,
        "room_dqn": dqn,
        "grids": grids,
        "seconds": parts.sections,
        "cpu_seconds": parts.cpu,
    }
    path = results_path(cfg)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(raw, indent=1, default=float))
    print(f"wrote {path}", file=sys.stderr)
    return json.loads(path.read_text())


__all__ = ["Config", "ROOM_TASKS", "results_path", "run"]
