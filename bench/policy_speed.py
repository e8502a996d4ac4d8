"""Decision time of HFO policies: microseconds per ``act`` (one observation, as a player decides
each cycle; the offense seat's) and per row of ``act_batch`` (the learned policies, many trials at once).

    python bench/policy_speed.py [--checkpoint PATH ...] [--repeats 5] [--calls 2000]

The observations are the 1v1 offense seat's, recorded from the teacher's own trials (so the
networks see the states they were trained on). Each figure is the best of ``--repeats`` runs (the
machine is shared; the best run is the least disturbed one). Without ``--checkpoint`` the default
zoo's checkpoints (``runs/agents/models/*.pt``, from ``make main``) are timed where they exist.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import teachers
from agents.hfo.rollout import collect
from agents.policies import resolve_policy
from sim.hfo import HFOConfig

ROOT = Path(__file__).resolve().parents[1]
ZOO = ("mlp_shuffled", "lstm_episodic", "mlp_shuffled_dagger3")


def best_of(repeats: int, run, *args) -> float:
    return min(run(*args) for _ in range(repeats))


def per_act_us(policy, spec, observations: np.ndarray) -> float:
    policy.reset(spec, seed=1)
    started = time.perf_counter()
    for observation in observations:
        policy.act(observation)
    return 1e6 * (time.perf_counter() - started) / len(observations)


def per_row_us(policy, observations: np.ndarray, rows: int = 32) -> float:
    starts = np.ones(rows, dtype=bool)
    steps = max(1, len(observations) // rows)
    started = time.perf_counter()
    for t in range(steps):
        policy.act_batch(observations[t * rows : (t + 1) * rows], starts if t == 0 else ~starts)
    return 1e6 * (time.perf_counter() - started) / (steps * rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--checkpoint", action="append", help="a .pt file (repeatable)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--calls", type=int, default=2000, help="act calls per run")
    args = parser.parse_args(argv)
    config = HFOConfig(seed=3)
    spec = config.seat_specs()[0]
    data = collect(config, [teachers.make("teacher"), teachers.make("goalie")], args.calls, slots=4)
    observations = np.asarray(data.observations[: args.calls], dtype=np.float64)
    zoo = [ROOT / "runs/agents/models" / f"{name}.pt" for name in ZOO]
    checkpoints = args.checkpoint or [str(path) for path in zoo if path.exists()]
    for name in ["teacher", "offense", *checkpoints]:
        policy = resolve_policy(name)
        label = Path(name).stem
        print(f"{label}_act_us: {best_of(args.repeats, per_act_us, policy, spec, observations):.1f}")
        if getattr(policy, "batched", False):
            print(f"{label}_act_batch_row_us: {best_of(args.repeats, per_row_us, policy, observations):.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
