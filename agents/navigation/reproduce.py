"""Regenerate docs/results/navigation.md: the thesis's navigation experiments on Touchline's arenas.

    python -m agents.navigation.reproduce [--out docs/results/navigation.md] [--help]

Runs, in order: direct imitation with the thesis CNN on the four room tasks (and the teachers on
the same rounds), active imitation on follow the line, DQN on the rooms, and DQN on the 5/15/30
grids with fixed and adaptive target updates and with and without reward shaping. The defaults are
sized for about 15 minutes on one CPU core; every number on the page comes from this run.
"""

from __future__ import annotations

import argparse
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
TASK_TITLES = {"flag": "reach the flag", "object": "reach object", "line": "follow the line", "disks": "eat all disks"}
THESIS_IMITATION = {"flag": 0.962, "object": 0.531, "line": 0.407, "disks": 1051}
THESIS_TEACHER_DISKS = 1073
THESIS_DQN = {"flag": 0.064, "object": 0.060, "line": 0.0, "disks": 51}


@dataclass(frozen=True)
class Config:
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
    from_results: str = field(
        default="",
        metadata={"help": "rewrite the page and plots from a results.json of an earlier run, running nothing"},
    )


def parse_args() -> Config:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for f in dataclasses.fields(Config):
        kind = f.type if isinstance(f.type, type) else type(f.default)
        if isinstance(f.default, tuple):
            parser.add_argument(
                f"--{f.name.replace('_', '-')}", type=int, nargs="+", default=f.default, help=f.metadata["help"]
            )
        else:
            parser.add_argument(f"--{f.name.replace('_', '-')}", type=kind, default=f.default, help=f.metadata["help"])
    args = vars(parser.parse_args())
    return Config(**{k: tuple(v) if isinstance(v, list) else v for k, v in args.items()})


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


# -- the page ------------------------------------------------------------------------------------------
def plots(out_dir: Path, imit: dict, active: dict, dqn: dict, grids: dict, cfg: Config) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in ROOM_TASKS if t != "disks"]
    x = np.arange(len(tasks))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(x - 0.3, [imit[t]["teacher"]["success"] for t in tasks], 0.2, label="teacher (ours)")
    ax.bar(x - 0.1, [imit[t]["agent"]["success"] for t in tasks], 0.2, label="CNN imitation (ours)")
    ax.bar(x + 0.1, [THESIS_IMITATION[t] for t in tasks], 0.2, label="CNN imitation (thesis)")
    ax.bar(x + 0.3, [dqn[t]["success"] for t in tasks], 0.2, label="DQN (ours)")
    ax.set_xticks(x, [TASK_TITLES[t] for t in tasks])
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "rooms.png", dpi=110)
    plt.close(fig)

    history = active["history"]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([h["queries"] for h in history], [h["success"] for h in history], "o-", label="active imitation")
    ax.axhline(
        imit["line"]["agent"]["success"], color="grey", ls="--", label=f"direct imitation, {cfg.demo_frames} frames"
    )
    ax.set_xlabel("teacher queries (on top of the initial frames)")
    ax.set_ylabel("follow the line: success")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "active.png", dpi=110)
    plt.close(fig)

    sizes = list(grids)
    fig, axes = plt.subplots(1, len(sizes), figsize=(4 * len(sizes), 3.3), squeeze=False)
    for ax, size in zip(axes[0], sizes, strict=True):
        for label, run in grids[size]["runs"].items():
            epochs = np.arange(1, len(run["scores"]) + 1) * cfg.grid_epoch_steps
            ax.plot(epochs, run["scores"], label=label)
        ax.set_title(f"{size} x {size}: fixed vs adaptive target update")
        ax.set_xlabel("training steps")
        ax.set_ylabel("score (successful test rounds)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "grid_target_update.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(sizes), figsize=(4 * len(sizes), 3.3), squeeze=False)
    for ax, size in zip(axes[0], sizes, strict=True):
        for label, run in grids[size]["shaping"].items():
            if run is None:
                continue
            epochs = np.arange(1, len(run["scores"]) + 1) * cfg.grid_epoch_steps
            ax.plot(epochs, run["scores"], ls="-" if "shaped" in label else "--", label=label)
        ax.set_title(f"{size} x {size}: with and without shaping")
        ax.set_xlabel("training steps")
        ax.set_ylabel("score (successful test rounds)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "grid_shaping.png", dpi=110)
    plt.close(fig)


def percent(x: float) -> str:
    return f"{100 * x:.1f}%"


def write_page(path: Path, cfg: Config, imit: dict, active: dict, dqn: dict, grids: dict, clock: Clock) -> None:
    total = sum(clock.sections.values())
    rel = path.parent / "navigation"
    L = []
    L.append("# Navigation: the thesis's pixel agents on Touchline's arenas\n")
    L.append(
        "Generated by `python -m agents.navigation.reproduce` (every number below comes from that run; "
        "the thesis's figures are quoted beside ours). Arenas: docs/NAVIGATION.md.\n"
    )
    L.append("## Budget\n")
    L.append("| quantity | thesis | this run |\n|---|---|---|")
    L.append(f"| teacher frames per room task | 20,000 | {cfg.demo_frames} |")
    L.append(f"| CNN epochs | not stated | {cfg.cnn_epochs} (RMSprop, lr {cfg.cnn_lr}) |")
    L.append(
        f"| CNN input | 120x90 | {120 // cfg.downsample}x{90 // cfg.downsample} "
        f"({cfg.downsample}x{cfg.downsample} block average of the 120x90 frame) |"
    )
    L.append(f"| evaluation rounds per room task | 1000 | {cfg.eval_rounds} (DQN: {cfg.room_dqn_eval_rounds}) |")
    L.append(f"| DQN training on rooms | 100 epochs | {cfg.room_dqn_steps} steps per task |")
    L.append(
        "| DQN training on grids | 1000 epochs x 2500 steps | "
        + ", ".join(f"{s}x{s}: {n} steps" for s, n in zip(cfg.grid_sizes, cfg.grid_steps, strict=True))
        + f"; a greedy test round every {cfg.grid_epoch_steps} steps |"
    )
    cpu = sum(clock.cpu.values())
    L.append(
        f"| time of this run | | {cpu / 60:.1f} min CPU, {total / 60:.1f} min wall "
        "(one torch thread, on a 2-core machine shared with other work) |\n"
    )
    L.append("CPU seconds per part: " + ", ".join(f"{k} {v:.0f}" for k, v in clock.cpu.items()) + ".\n")

    L.append("## Direct imitation on the rooms\n")
    L.append(f"![rooms]({rel.name}/rooms.png)\n")
    L.append("| task | teacher (ours) | CNN imitation (ours) | CNN imitation (thesis) | DQN (ours) | DQN (thesis) |")
    L.append("|---|---|---|---|---|---|")
    for t in ROOM_TASKS:
        if t == "disks":
            per = cfg.eval_rounds
            L.append(
                f"| {TASK_TITLES[t]} (disks eaten in {per} rounds) | {imit[t]['teacher']['disks']} | "
                f"{imit[t]['agent']['disks']} | "
                f"1051 in 1000 rounds (teacher 1073) | {dqn[t]['disks']} in {cfg.room_dqn_eval_rounds} | 51 in 1000 |"
            )
        else:
            L.append(
                f"| {TASK_TITLES[t]} | {percent(imit[t]['teacher']['success'])} | "
                f"{percent(imit[t]['agent']['success'])} | "
                f"{percent(THESIS_IMITATION[t])} | {percent(dqn[t]['success'])} | {percent(THESIS_DQN[t])} |"
            )
    L.append("")
    outcomes = "; ".join(f"{TASK_TITLES[t]}: {imit[t]['agent']['outcomes']}" for t in ROOM_TASKS)
    L.append(f"Outcomes of the CNN's rounds: {outcomes}.\n")
    final_losses = ", ".join(f"{TASK_TITLES[t]} {imit[t]['losses'][-1]:.2f}" for t in ROOM_TASKS)
    L.append(
        f"Training cross-entropy after the last epoch: {final_losses} (ln 3 = 1.10 is chance): the networks are "
        "far from fitting the teacher's actions at this budget; whether the thesis's 20,000 frames and more epochs "
        "close the gap is not tested here.\n"
    )

    L.append("## Active imitation on follow the line\n")
    L.append(f"![active]({rel.name}/active.png)\n")
    L.append(
        "| iteration | teacher queries so far | training samples | frames played | success |\n|---|---|---|---|---|"
    )
    for i, h in enumerate(active["history"]):
        L.append(f"| {i} | {h['queries']} | {h['samples']} | {h['played']} | {percent(h['success'])} |")
    L.append(
        f"\nStart: the direct-imitation network and its {cfg.demo_frames} teacher frames; "
        f"each iteration plays {cfg.active_rounds} rounds, "
        f"querying the teacher when the entropy of the CNN's action distribution exceeds {cfg.active_threshold} nats, "
        f"then retrains {cfg.active_epochs} epochs on the augmented set.\n"
    )

    L.append("## DQN on the grids\n")
    L.append(f"![target update]({rel.name}/grid_target_update.png)\n")
    L.append(f"![shaping]({rel.name}/grid_shaping.png)\n")
    L.append("Final score (successful greedy test rounds) of each run:\n")
    L.append("| grid | run | final score | test rounds | target copies |\n|---|---|---|---|---|")
    for size, g in grids.items():
        for label, run in {**g["runs"], **{k: v for k, v in g["shaping"].items() if "plain, epsilon 1.0" != k}}.items():
            L.append(
                f"| {size}x{size} | {label} | {run['scores'][-1]} | {len(run['scores'])} | {run['target_updates']} |"
            )
    L.append(
        f"\nShaping runs use the fixed period {min(cfg.grid_periods)}; "
        f"`plain, epsilon 1.0` is the `fixed {min(cfg.grid_periods)}` run. "
        f"The potential network was fitted on {cfg.shaping_trajectories} teacher trajectories "
        "from random start cells.\n"
    )

    L.append("## Which claims of the thesis hold here\n")
    L.extend(claims(cfg, imit, active, dqn, grids))
    path.write_text("\n".join(L) + "\n")


def _claim(text: str, rows: list[tuple[int, float, float]], a_label: str, b_label: str) -> str:
    """One claim line: it holds when the first score beats the second on every grid size."""
    holds = all(a > b for _, a, b in rows)
    cases = "; ".join(f"{size}x{size}: {a_label} {a} vs {b_label} {b}" for size, a, b in rows)
    return f"- *{text}*: {'holds' if holds else 'does not hold'} ({cases})."


def claims(cfg: Config, imit: dict, active: dict, dqn: dict, grids: dict) -> list[str]:
    out = []
    order = sorted(("flag", "object", "line"), key=lambda t: -imit[t]["agent"]["success"])
    thesis_order = ["flag", "object", "line"]
    out.append(
        "- *Direct imitation solves reach the flag best, then reach object, then follow the line* "
        "(thesis 96.2 / 53.1 / 40.7%): "
        f"our order is {' > '.join(TASK_TITLES[t] for t in order)} "
        f"({' / '.join(percent(imit[t]['agent']['success']) for t in order)}); "
        + ("the order holds." if order == thesis_order else "the order does not hold.")
    )
    ratio = imit["disks"]["agent"]["disks"] / max(1, imit["disks"]["teacher"]["disks"])
    out.append(
        "- *Imitation eats nearly as many disks as the teacher* (thesis 1051 vs 1073, 98%): "
        f"ours {imit['disks']['agent']['disks']} "
        f"vs {imit['disks']['teacher']['disks']} ({100 * ratio:.0f}%); "
        + ("holds." if ratio >= 0.9 else "does not hold at our budget.")
    )
    better = all(imit[t]["agent"]["success"] >= dqn[t]["success"] for t in ("flag", "object", "line")) and (
        imit["disks"]["agent"]["disks"] / cfg.eval_rounds >= dqn["disks"]["disks"] / cfg.room_dqn_eval_rounds
    )
    out.append(
        "- *DQN from pixels is far below direct imitation on the rooms*: "
        + ("holds on every task" if better else "does not hold on every task")
        + f" (DQN: {', '.join(percent(dqn[t]['success']) for t in ('flag', 'object', 'line'))}; our DQN had "
        f"{cfg.room_dqn_steps} steps per task, far less than the thesis's 100 epochs)."
    )
    h = active["history"]
    gain = h[-1]["success"] - h[0]["success"]
    out.append(
        f"- *Active imitation improves follow the line markedly with few samples*: from {percent(h[0]['success'])} to "
        f"{percent(h[-1]['success'])} with {h[-1]['queries']} queries (direct imitation with {cfg.demo_frames} frames: "
        f"{percent(imit['line']['agent']['success'])}); "
        + ("holds." if gain >= 0.1 else "not shown by our run (the gain is under 10 points).")
    )
    adaptive_wins, shaping_wins, shaping_low_eps = [], [], []
    for size, g in grids.items():
        fixed = [r["scores"][-1] for k, r in g["runs"].items() if k.startswith("fixed")]
        adaptive_wins.append((size, g["runs"]["adaptive 0.02"]["scores"][-1], max(fixed)))
        s = g["shaping"]
        if s["plain, epsilon 1.0"] is not None:
            shaping_wins.append((size, s["shaped, epsilon 1.0"]["scores"][-1], s["plain, epsilon 1.0"]["scores"][-1]))
        shaping_low_eps.append((size, s["shaped, epsilon 0.4"]["scores"][-1], s["plain, epsilon 0.4"]["scores"][-1]))
    out.append(_claim("The adaptive target update beats every fixed period", adaptive_wins, "adaptive", "best fixed"))
    out.append(_claim("Shaping from demonstrations learns faster", shaping_wins, "shaped", "plain"))
    out.append(
        _claim("Shaping helps most with little exploration (initial epsilon 0.4)", shaping_low_eps, "shaped", "plain")
    )
    big = max(grids)
    learned_big = max(r["scores"][-1] for r in grids[big]["runs"].values())
    small = min(grids)
    learned_small = max(r["scores"][-1] for r in grids[small]["runs"].values())
    out.append(
        f"- *DQN learns {small}x{small} but struggles on {big}x{big}*: best score {learned_small} on {small}x{small}, "
        f"{learned_big} on {big}x{big}; " + ("holds." if learned_small > learned_big else "does not hold.")
    )
    out.append(
        "\nThe grid runs are about 1/1000 of the thesis's training, so the curves show the start of learning only; "
        "a fixed period at least as long as a run never copies the network within it, so one run stands for all "
        "such periods."
    )
    return out


def rewrite(cfg: Config) -> None:
    """Page and plots from the results.json of an earlier run (with that run's configuration)."""
    raw = json.loads(Path(cfg.from_results).read_text())
    stored = {k: tuple(v) if isinstance(v, list) else v for k, v in raw["config"].items()}
    stored.update(out=cfg.out, from_results=cfg.from_results)
    run_cfg = Config(**{k: v for k, v in stored.items() if k in {f.name for f in dataclasses.fields(Config)}})
    clock = Clock()
    clock.sections, clock.cpu = raw["seconds"], raw["cpu_seconds"]
    grids = {int(k): v for k, v in raw["grids"].items()}
    out = Path(cfg.out)
    (out.parent / "navigation").mkdir(parents=True, exist_ok=True)
    plots(out.parent / "navigation", raw["imitation"], raw["active"], raw["room_dqn"], grids, run_cfg)
    write_page(out, run_cfg, raw["imitation"], raw["active"], raw["room_dqn"], grids, clock)
    print(f"rewrote {out} from {cfg.from_results}")


def main(cfg: Config) -> None:
    torch.set_num_threads(1)
    if cfg.from_results:
        rewrite(cfg)
        return
    out = Path(cfg.out)
    out_dir = out.parent / "navigation"
    out_dir.mkdir(parents=True, exist_ok=True)
    clock = Clock()
    imit = imitation(cfg, clock)
    active = active_imitation(cfg, clock, imit["line"])
    dqn = room_dqn(cfg, clock)
    grids = grid_experiments(cfg, clock)
    plots(out_dir, imit, active, dqn, grids, cfg)
    write_page(out, cfg, imit, active, dqn, grids, clock)
    raw = {
        "config": dataclasses.asdict(cfg),
        "imitation": {t: {k: v for k, v in r.items() if k not in ("model", "data")} for t, r in imit.items()},
        "active": active,
        "room_dqn": dqn,
        "grids": {str(k): v for k, v in grids.items()},
        "seconds": clock.sections,
        "cpu_seconds": clock.cpu,
    }
    (out_dir / "results.json").write_text(json.dumps(raw, indent=1, default=float))
    print(f"wrote {out} and {out_dir}/")


if __name__ == "__main__":
    main(parse_args())
