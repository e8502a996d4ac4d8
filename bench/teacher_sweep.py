"""The thesis teacher's one free parameter, measured in the real HFO against HFO's own goalie npc.

The thesis describes its teacher in words (shoot at the top post when the goal centre's proximity
feature is above 0.5, dribble towards the goal centre otherwise, dash to the ball when it is not
kickable) and reports 44.37% goals, 51.43% captured, 4.19% out of bounds and 0% out of time against
HFO's goalie (docs/REFERENCES.md). With this HFO's feature encoding the 0.5 threshold shoots from
21.5 m and does not give those figures. This bench plays the teacher with each threshold in the
real HFO, 1v1 against the agent2d goalie npc, and prints the four outcome rates, so the threshold is
chosen on these (tuning) seeds and checked on others (``touchline evaluate --engine hfo``).

    python bench/teacher_sweep.py --hfo-dir DIR [--values 0.5,0.55,0.6,0.65,0.7] [--trials 200]
                                  [--seed 500] [--noisy] [--json]

Without HFO it prints why and exits 0.
"""

from __future__ import annotations

import argparse
import json
import sys

import teachers
from sim import features as F
from sim.hfo import OUTCOMES, HFOConfig
from sim.reference.driver import run_trials_in_hfo
from sim.reference.locate import HFONotFound, find_hfo
from sim.stats import outcome_summary

THESIS = {"GOAL": 44.37, "CAPTURED_BY_DEFENSE": 51.43, "OUT_OF_BOUNDS": 4.19, "OUT_OF_TIME": 0.0}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--values", default="0.5,0.55,0.6,0.65,0.7", help="shoot thresholds (proximity feature)")
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seed", type=int, default=500, help="tuning seeds: not the ones results are reported on")
    parser.add_argument("--noisy", action="store_true", help="perception noise on (default: --fullstate, the thesis's)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        hfo_dir = find_hfo(args.hfo_dir)
    except HFONotFound as error:
        print(f"bench/teacher_sweep.py skipped: {error}")
        return 0
    config = HFOConfig(trials=args.trials, seed=args.seed, fullstate=not args.noisy)
    rows = []
    if not args.json:
        print(f"{'prox.':>5} {'shoots':>8} " + " ".join(f"{o.name[:9]:>10}" for o in OUTCOMES))
    for value in (float(v) for v in args.values.split(",")):
        teacher = teachers.make("teacher")
        teacher.shoot_proximity = value
        run = run_trials_in_hfo(config, [teacher, None], hfo_dir=hfo_dir)
        summary = outcome_summary(run.records)
        rates = {o.name: 100 * summary["outcomes"][o.name]["rate"] for o in OUTCOMES}
        worst = max(abs(rates[name] - THESIS[name]) for name in THESIS)
        rows.append(
            {"shoot_proximity": value, "metres": F.distance_from_proximity(value), "rates": rates, "worst": worst}
        )
        if not args.json:
            cells = " ".join(f"{rates[o.name]:9.1f}%" for o in OUTCOMES)
            print(f"{value:5.2f} {rows[-1]['metres']:6.1f} m {cells}   worst |diff| {worst:5.1f}", flush=True)
    if args.json:
        print(json.dumps({"trials": args.trials, "seed": args.seed, "fullstate": not args.noisy, "rows": rows}))
    else:
        print(f"(thesis: {THESIS}; {args.trials} trials per row, seed {args.seed}, vs HFO's agent2d goalie npc)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
