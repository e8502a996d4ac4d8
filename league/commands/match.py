"""``touchline match``: play one full match between two hand-coded teams in-process, optionally logged."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from league.commands import bounded, seed_number
from sim.match import MatchRules
from sim.params import ConfigError
from teachers.teams import TEAMS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    teams = ", ".join(TEAMS)
    parser.add_argument(
        "--left", default="formation", help=f"the left team: {teams}, or a learned team's .pt (default formation)"
    )
    parser.add_argument("--right", default="formation", help="the right team, as --left (default formation)")
    parser.add_argument("--half-time", type=bounded(1), default=3000, help="cycles per half (default 3000)")
    parser.add_argument(
        "--extra-halves",
        type=bounded(0),
        default=2,
        help="extra halves of 1000 cycles played after a draw (default 2, as rcssserver; 0: none)",
    )
    parser.add_argument("--players", type=bounded(1, 11), default=11, help="players per team, 1..11 (default 11)")
    parser.add_argument("--seed", type=seed_number, default=1)
    parser.add_argument("--deterministic", action="store_true", help="no action or movement noise")
    parser.add_argument("--fullstate", action="store_true", help="perfect perception")
    parser.add_argument("--log", help="write the match log (.npz) here: `touchline replay LOG.npz` draws it")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    from league.season import make_team
    from sim import match_log

    if args.log and not args.log.endswith(".npz"):
        raise ConfigError(f"--log {args.log}: a match log is an .npz file")
    rules = MatchRules(half_time=args.half_time, nr_extra_halfs=args.extra_halves)
    record, log = match_log.play_logged_match(
        make_team(args.left),
        make_team(args.right),
        rules=rules,
        seed=args.seed,
        players=(args.players, args.players),
        deterministic=args.deterministic,
        fullstate=args.fullstate,
    )
    summary = record.summary()
    summary["calls"] = {name: count for name, count in summary["calls"].items() if count}
    summary["seed"] = args.seed
    if args.log:
        summary["log"] = str(match_log.write(Path(args.log), log))
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    (a, b), calls = record.score, summary["calls"]
    print(f"{record.left} {a} : {b} {record.right}  (seed {args.seed})")
    print(
        f"{record.cycles} cycles in {record.seconds:.1f} s ({summary['cycles_per_s']} cycles/s); "
        f"invalid commands {summary['invalid'][0]} and {summary['invalid'][1]}"
    )
    print("calls: " + ", ".join(f"{name} {count}" for name, count in calls.items()))
    if args.log:
        print(f"log: {summary['log']}")
    return 0
