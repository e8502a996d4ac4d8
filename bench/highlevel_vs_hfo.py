"""HFO's high-level actions in Touchline and in the real HFO: the same high-level policies, outcomes.

Each policy decides in HFO's high-level actions (``sim.highlevel``). In Touchline its seat's
controller plays each decision as low-level commands; in the real HFO the decision goes to HFO's
``act`` as HFO's own high-level action, and HFO's agent2d behaviours play it
(``sim.reference.driver``). 1v1 against a Touchline goalie (``--goalie``, default
``teachers.make("goalie")``) in both, HFO's defense agent there (``--agent-play-goalie``), noise
on, HFO's default placement and limits.
Policies (``teachers.highlevel``): ``scripted`` (SHOOT within 20 m, else DRIBBLE with the ball, MOVE
without) and ``random`` (HFO's high-level random agent: SHOOT or DRIBBLE at even odds with the ball,
MOVE without). Each HFO row is tested against the Touchline row (chi-square on the four outcomes,
two-proportion z on goals) and the goal-rate difference is printed.

    python bench/highlevel_vs_hfo.py [--hfo-dir DIR] [--trials 300] [--policy scripted] [--goalie simple_goalie]
                                     [--fullstate] [--carry trial|run] [--json]

Without HFO (no ``--hfo-dir`` and no ``TOUCHLINE_HFO_DIR``) it prints why and exits 0.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from vs_hfo import _row, compare_rows, format_rows, format_tests  # bench/ is the script's directory

import teachers
from sim.hfo import CARRIES, HFOConfig, run_trials
from sim.reference.driver import run_trials_in_hfo
from sim.reference.locate import HFONotFound, find_hfo
from teachers.highlevel import RandomHighLevel, ScriptedHighLevel

POLICIES = {"scripted": ScriptedHighLevel, "random": RandomHighLevel}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--trials", type=int, default=300, help="trials per policy and engine")
    parser.add_argument("--policy", action="append", choices=sorted(POLICIES), help="default: scripted, random")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--goalie", default="goalie", help="the goalie, a teachers name (default: goalie)")
    parser.add_argument("--fullstate", action="store_true", help="no view cone and no noise in sight, in both")
    parser.add_argument(
        "--carry",
        choices=CARRIES,
        default="trial",
        help="Touchline's HFOConfig.carry: a trial from its seed alone (trial, the default) or carrying what "
        "HFO's server and agent processes carry from the trials before (run: angles, beliefs, SHOOT's stale course)",
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        hfo_dir = find_hfo(args.hfo_dir)
    except HFONotFound as error:
        print(f"bench/highlevel_vs_hfo.py skipped: {error}")
        return 0
    config = HFOConfig(trials=args.trials, seed=args.seed, fullstate=args.fullstate, carry=args.carry)
    rows, tests = [], []
    for name in args.policy or ["scripted", "random"]:
        started = time.perf_counter()
        records = run_trials(config, [POLICIES[name](), teachers.make(args.goalie)])
        seconds = time.perf_counter() - started
        reference = _row(name, args.goalie, "touchline", records, sum(r.cycles for r in records), seconds)
        run = run_trials_in_hfo(config, [POLICIES[name](), teachers.make(args.goalie)], hfo_dir=hfo_dir)
        row = _row(name, args.goalie, "hfo (agent)", run.records, run.cycles, run.seconds)
        rows += [reference, row]
        tests.append({"policy": name, "engine": row["engine"], **compare_rows(reference, row)})
        if not args.json:
            print(f"{name}: done", file=sys.stderr)
    if args.json:
        print(json.dumps({"trials": args.trials, "seed": args.seed, "fullstate": args.fullstate, "rows": rows}))
        return 0
    sight = "full state" if args.fullstate else "noise on"
    print(
        f"1v1 high-level policies, {args.trials} trials per row, seed {args.seed}, {sight}, Touchline's carry "
        f"{args.carry}; Touchline vs HFO (sync)"
    )
    print(format_rows(rows))
    print("\nEach HFO row against the Touchline row (goal HFO-T: the goal-rate difference; p > 0.01: not shown")
    print("different); speed: Touchline in-process over HFO's sync mode:")
    print(format_tests(tests))
    return 0


if __name__ == "__main__":
    sys.exit(main())
