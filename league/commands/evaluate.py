"""``touchline evaluate``: outcome rates with 95% Wilson intervals for one or more policies over
exactly N seeded trials against the goalie (noise on), and tests between them.

``--engine hfo --hfo-dir DIR`` plays the same trials in the real HFO instead (``sim.reference``): the
policy in HFO's offense agent seat, the goalie as HFO's defense agent (``--agent-play-goalie``), or
HFO's own agent2d goalie with ``--defense npc``."""

from __future__ import annotations

import argparse
import json
import sys

from tqdm import tqdm

from agents.hfo.evaluate import compare, evaluate, format_comparisons
from agents.policies import SPEC_HELP, resolve_policy
from league.commands import bounded, seed_number, trial_count
from league.stats import format_table
from sim.config import load_toml
from sim.hfo import HFOConfig
from sim.params import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--policy",
        action="append",
        required=True,
        help=f"{SPEC_HELP}; repeat to compare (the first is the reference)",
    )
    parser.add_argument("--trials", type=trial_count, default=1000, help="exactly this many trials per policy")
    parser.add_argument("--seed", type=seed_number, default=1, help="HFO seed (trial i uses trial_seed(seed, i))")
    parser.add_argument(
        "--defense", default="goalie", help="the goalie's policy (the same specs; npc: HFO's own, with --engine hfo)"
    )
    parser.add_argument("--slots", type=bounded(1), default=500, help="trials played side by side (batched)")
    parser.add_argument("--config", help="TOML file with an [hfo] table (offense/defense stay 1v1)")
    parser.add_argument("--json", action="store_true", help="print the summaries and tests as JSON")
    parser.add_argument(
        "--engine",
        choices=("touchline", "hfo"),
        default="touchline",
        help="touchline (in-process) or hfo: the real HFO from --hfo-dir (https://github.com/LARG/HFO)",
    )
    parser.add_argument("--hfo-dir", help="a built HFO for --engine hfo (default: $TOUCHLINE_HFO_DIR)")


def run(args: argparse.Namespace) -> int:
    if args.config:
        load_toml(args.config, tables=("hfo",))  # a misspelled table is refused, not ignored
    base = HFOConfig.from_toml(args.config) if args.config else HFOConfig()
    if args.trials < 1:
        raise ConfigError(f"--trials must be >= 1, got {args.trials}")
    config = base.replace(offense=1, defense=1, trials=args.trials, seed=args.seed)
    hfo_dir = None
    if args.engine == "hfo":
        from sim.reference.locate import find_hfo

        hfo_dir = find_hfo(args.hfo_dir)  # before any policy loads: a missing HFO says so at once
    elif args.defense == "npc":
        raise ConfigError("--defense npc is HFO's own goalie: it needs --engine hfo")
    named = []
    for name in args.policy:
        policy = resolve_policy(name)
        label = getattr(policy, "name", name)
        with tqdm(
            total=config.trials, desc=label, unit="trial", disable=args.json or None, file=sys.stderr, leave=False
        ) as bar:
            if hfo_dir is not None:
                summary = _evaluate_in_hfo(policy, args.defense, config, hfo_dir, lambda record, bar=bar: bar.update(1))
            else:
                summary = evaluate(
                    policy,
                    [resolve_policy(args.defense)],
                    config,
                    slots=args.slots,
                    on_trial=lambda record, bar=bar: bar.update(1),
                )
        summary.pop("records")
        summary["policy"] = name
        named.append((label, summary))
    tests = compare(named) if len(named) > 1 else []
    if args.json:
        print(
            json.dumps(
                {
                    "config": {
                        "trials": config.trials,
                        "seed": config.seed,
                        "defense": args.defense,
                        "engine": args.engine,
                    },
                    "policies": [s for _, s in named],
                    "tests": tests,
                },
                indent=2,
            )
        )
        return 0
    engine = " in the real HFO" if args.engine == "hfo" else ""
    print(f"HFO 1v1 against {args.defense}{engine}, {config.trials} trials each, seed {config.seed}")
    print(format_table(named))
    for label, summary in named:
        print(f"  {label}: {summary['seconds']:.1f} s, {summary['cycles_per_second']} cycles/s")
    if tests:
        print("\ntests against the first policy (chi-square on the outcomes, two-proportion z on goals):")
        print(format_comparisons(tests))
    return 0


def _evaluate_in_hfo(policy, defense: str, config: HFOConfig, hfo_dir, on_trial) -> dict:
    """``evaluate``'s summary for trials played in the real HFO."""
    from sim.reference.driver import run_trials_in_hfo
    from sim.stats import outcome_summary

    goalie = None if defense == "npc" else resolve_policy(defense)
    run = run_trials_in_hfo(config, [policy, goalie], hfo_dir=hfo_dir, on_trial=on_trial)
    summary = outcome_summary(run.records)
    summary["seconds"] = round(run.seconds, 3)
    summary["cycles_per_second"] = round(run.cycles_per_second)
    summary["seed"] = config.seed
    summary["records"] = run.records
    return summary
