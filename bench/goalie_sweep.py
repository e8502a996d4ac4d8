"""Goal rates of the thesis teacher and ``offense`` against variants of Touchline's goalie.

For re-tuning the goalie (``teachers.hfo.Goalie``) so that it stands in for agent2d's: each variant
sets the goalie's ``depth_fraction``, ``max_depth``, ``intercept_distance`` and ``lead_cycles``, and
both offense policies play it in 1v1 (noise on unless ``--fullstate``), on held-out seeds (default
777, not the seeds of the tests or the pages). Compare with the real HFO's agent2d goalie from
``python bench/vs_hfo.py`` (the "hfo (npc)" rows).

    python bench/goalie_sweep.py [--trials 150] [--seed 777] [--fullstate] 0.12,6,12,3 0.3,12,25,5 ...
"""

from __future__ import annotations

import argparse

import teachers
from sim.hfo import HFOConfig, run_trials
from sim.stats import outcome_summary
from teachers.hfo import Goalie

FIELDS = ("depth_fraction", "max_depth", "intercept_distance", "lead_cycles")


def goal_rate(policy: str, goalie: Goalie, config: HFOConfig) -> float:
    records = run_trials(config, [teachers.make(policy), goalie])
    return 100.0 * outcome_summary(records)["outcomes"]["GOAL"]["rate"]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("variants", nargs="*", help="depth_fraction,max_depth,intercept_distance,lead_cycles")
    parser.add_argument("--trials", type=int, default=150)
    parser.add_argument("--seed", type=int, default=777)
    parser.add_argument("--fullstate", action="store_true")
    args = parser.parse_args(argv)
    config = HFOConfig(trials=args.trials, seed=args.seed, fullstate=args.fullstate)
    default = ",".join(str(getattr(Goalie, name)) for name in FIELDS)
    print(f"1v1, {args.trials} trials, seed {args.seed}, {'full state' if args.fullstate else 'noise on'}")
    print(f"{'variant (' + ', '.join(FIELDS) + ')':<64} {'teacher':>8} {'offense':>8}")
    for text in args.variants or [default]:
        values = [float(v) for v in text.split(",")]
        if len(values) != len(FIELDS):
            parser.error(f"a variant needs {len(FIELDS)} numbers ({', '.join(FIELDS)}), got {text!r}")
        goalie = Goalie()
        for name, value in zip(FIELDS, values, strict=True):
            setattr(goalie, name, value)
        teacher, offense = goal_rate("teacher", goalie, config), goal_rate("offense", goalie, config)
        print(f"{text:<64} {teacher:7.1f}% {offense:7.1f}%", flush=True)


if __name__ == "__main__":
    main()
