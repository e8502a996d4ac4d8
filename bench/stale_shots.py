"""The stale courses SHOOT kicks when it finds none: their speeds and targets.

HFO's SHOOT with every course blocked kicks the first course of the agent process's last non-empty
list (docs/FIDELITY.md, "High-level actions"); with ``HFOConfig.carry = "run"`` Touchline
does the same. This plays the scripted high-level policy against the goalie and counts, at every
SHOOT that found no course, the course kicked instead: the figure behind ``sim.highlevel.STALE_SHOT``
(what a trial kicks before it has found any course).

    python bench/stale_shots.py [--trials 300] [--seed 4] [--carry run] [--policy scripted]
"""

from __future__ import annotations

import argparse
import collections

import numpy as np

import teachers
from sim.hfo import CARRIES, HFOConfig, run_trials
from sim.highlevel import STALE_SHOT, Controller
from teachers.highlevel import RandomHighLevel, ScriptedHighLevel

POLICIES = {"scripted": ScriptedHighLevel, "random": RandomHighLevel}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--seed", type=int, default=4)
    parser.add_argument("--carry", choices=CARRIES, default="run")
    parser.add_argument("--policy", choices=sorted(POLICIES), default="scripted")
    parser.add_argument("--goalie", default="goalie")
    args = parser.parse_args(argv)
    kicked: list[tuple[float, float, bool]] = []
    shoot = Controller.shoot

    def counting_shoot(self, view):
        if view.kickable and self._shot(view, consider_distance=False) is None:
            stale = self._stale
            kicked.append((float(stale.target[1]), float(stale.speed), stale is STALE_SHOT))
        return shoot(self, view)

    Controller.shoot = counting_shoot
    try:
        config = HFOConfig(trials=args.trials, seed=args.seed, carry=args.carry)
        run_trials(config, [POLICIES[args.policy](), teachers.make(args.goalie)])
    finally:
        Controller.shoot = shoot
    print(
        f"{args.policy} against {args.goalie}, {args.trials} trials, seed {args.seed}, shot memory "
        f"{args.carry}: {len(kicked)} SHOOTs without a course, "
        f"{sum(k[2] for k in kicked)} of them before any course (STALE_SHOT)"
    )
    if kicked:
        targets, speeds = np.array([k[0] for k in kicked]), np.array([k[1] for k in kicked])
        counts = collections.Counter(np.round(speeds, 1).tolist()).most_common(6)
        print("speeds (m/cycle: kicks):", ", ".join(f"{speed:.1f}: {n}" for speed, n in counts))
        print(f"target y percentiles 5/25/50/75/95: {np.round(np.percentile(targets, [5, 25, 50, 75, 95]), 2)}")
        print(f"|target y| within 5.0-5.64 m: {np.mean((np.abs(targets) >= 5.0) & (np.abs(targets) <= 5.64)):.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
