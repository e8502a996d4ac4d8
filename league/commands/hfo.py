"""``touchline hfo``: run seeded HFO trials in-process (any policy spec of ``agents.policies``)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from tqdm import tqdm

from agents.policies import SPEC_HELP, resolve_policy
from league.commands import bounded, seed_number, trial_count
from league.stats import format_table, outcome_summary
from sim.config import load_toml
from sim.hfo import HFOConfig, run_trials
from sim.params import ServerParams


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--offense",
        default="teacher",
        help=f"offense policy, one per offense player comma-separated or one for all: {SPEC_HELP}",
    )
    parser.add_argument(
        "--defense",
        default="goalie",
        help="defense policies, comma-separated; the first is the goalie (default: goalie; further players default "
        "to defender)",
    )
    parser.add_argument(
        "--offense-players",
        type=int,
        default=None,
        help="offense player count (default: the number of --offense names)",
    )
    parser.add_argument("--defense-players", type=int, default=None, help="defense player count")
    parser.add_argument("--trials", type=trial_count, default=1000)
    parser.add_argument("--seed", type=seed_number, default=1)
    parser.add_argument("--frames-per-trial", type=bounded(1), default=1000)
    parser.add_argument("--untouched-time", type=bounded(1), default=100)
    parser.add_argument("--fullstate", action="store_true", help="perfect perception")
    parser.add_argument("--deterministic", action="store_true", help="no action noise")
    parser.add_argument("--config", help="TOML file with [hfo] and [server] tables (flags override [hfo])")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def _names(text: str, count: int | None, fill: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    count = len(names) if count is None else count
    if len(names) == 1 and count > 1:
        names = names + [fill if fill else names[0]] * (count - 1)
    names = (names + [fill] * count)[:count]
    return names


def run(args: argparse.Namespace) -> int:
    if args.config:
        load_toml(args.config, tables=("hfo", "server"))  # a misspelled table is refused, not ignored
    params = ServerParams.from_toml(args.config) if args.config else ServerParams()
    base = HFOConfig.from_toml(args.config) if args.config else HFOConfig()
    offense_names = _names(args.offense, args.offense_players, "")
    offense_names = [name or offense_names[0] for name in offense_names]
    defense_names = _names(args.defense, args.defense_players, "defender") if args.defense else []
    config = base.replace(
        offense=len(offense_names),
        defense=len(defense_names),
        trials=args.trials,
        seed=args.seed,
        frames_per_trial=args.frames_per_trial,
        untouched_time=args.untouched_time,
        fullstate=args.fullstate or base.fullstate,
        deterministic=args.deterministic or base.deterministic,
    )
    policies = [resolve_policy(name) for name in offense_names + defense_names]
    started = time.perf_counter()
    with tqdm(total=config.trials, unit="trial", disable=args.json or None, file=sys.stderr) as bar:
        records = run_trials(config, policies, params=params, on_trial=lambda record: bar.update(1))
    elapsed = time.perf_counter() - started
    summary = outcome_summary(records)
    label = f"{'+'.join(offense_names)} v {'+'.join(defense_names) or 'nobody'}"
    summary.update(
        {
            "offense": offense_names,
            "defense": defense_names,
            "seed": config.seed,
            "seconds": round(elapsed, 3),
            "cycles_per_second": round(sum(r.cycles for r in records) / max(elapsed, 1e-9)),
        }
    )
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"HFO {config.offense}v{config.defense}, {config.trials} trials, seed {config.seed} "
            f"({elapsed:.1f} s, {summary['cycles_per_second']} cycles/s)"
        )
        print(format_table([(label, summary)]))
    return 0
