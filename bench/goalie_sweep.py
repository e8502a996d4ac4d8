"""Goal rates of the thesis teacher and ``offense`` against variants of Touchline's goalie.

For checking that the goalie (``teachers.goalie.Agent2dGoalie``, agent2d's re-written) stands in
for agent2d's: each variant sets the goalie's ``base_move_x`` (the line it keeps), ``x_back`` (how
far behind the goal centre the point its line to the ball aims at lies), ``ball_pred_cycle`` (how
far ahead it predicts the ball) and ``carrier_speed`` (how fast it believes an unlisted opponent runs
after the ball), and both offense policies play it in 1v1 (noise on unless ``--fullstate``), on
held-out seeds (default 777, not the seeds of the tests or the pages). Compare with the real HFO's
agent2d goalie from ``python bench/vs_hfo.py`` (the "hfo (npc)" rows).

    python bench/goalie_sweep.py [--trials 150] [--seed 777] [--fullstate] -49.8,7,5,1 -47,7,5,1 ...
"""

from __future__ import annotations

import argparse

import teachers
from sim.hfo import HFOConfig, run_trials
from sim.stats import outcome_summary
from teachers.goalie import Agent2dGoalie

FIELDS = ("base_move_x", "x_back", "ball_pred_cycle", "carrier_speed")


def goal_rate(policy: str, goalie: Agent2dGoalie, config: HFOConfig) -> float:
    records = run_trials(config, [teachers.make(policy), goalie])
    return 100.0 * outcome_summary(records)["outcomes"]["GOAL"]["rate"]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("variants", nargs="*", help=",".join(FIELDS))
    parser.add_argument("--trials", type=int, default=150)
    parser.add_argument("--seed", type=int, default=777)
    parser.add_argument("--fullstate", action="store_true")
    args = parser.parse_args(argv)
    config = HFOConfig(trials=args.trials, seed=args.seed, fullstate=args.fullstate)
    default = ",".join(str(getattr(Agent2dGoalie, name)) for name in FIELDS)
    print(f"1v1, {args.trials} trials, seed {args.seed}, {'full state' if args.fullstate else 'noise on'}")
    print(f"{'variant (' + ', '.join(FIELDS) + ')':<64} {'teacher':>8} {'offense':>8}")
    for text in args.variants or [default]:
        values = [float(v) for v in text.split(",")]
        if len(values) != len(FIELDS):
            parser.error(f"a variant needs {len(FIELDS)} numbers ({', '.join(FIELDS)}), got {text!r}")
        goalie = Agent2dGoalie()
        for name, value in zip(FIELDS, values, strict=True):
            setattr(goalie, name, value)
        teacher, offense = goal_rate("teacher", goalie, config), goal_rate("offense", goalie, config)
        print(f"{text:<64} {teacher:7.1f}% {offense:7.1f}%", flush=True)


if __name__ == "__main__":
    main()
