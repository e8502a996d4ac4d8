"""``touchline record``: record a policy's play as demonstrations (docs/AGENTS.md has the format).

In-process by default (the policy in the offense seat against the goalie); with ``--connect`` the
policy joins a running server session (``touchline serve``) as a network agent and its seat is
recorded from what it sees and does."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from agents.hfo.rollout import collect
from agents.policies import SPEC_HELP, resolve_policy
from league.commands import seed_number
from sim.config import ConfigError, load_toml
from sim.hfo import HFOConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", default="teacher", help=f"the policy to record: {SPEC_HELP}")
    parser.add_argument("--samples", type=int, default=20000, help="exactly this many (observation, action) rows")
    parser.add_argument(
        "--seed", type=seed_number, help="HFO seed of the recorded trials (default: [hfo] seed, else 1)"
    )
    parser.add_argument("--out", required=True, help="output directory (meta.json + arrays.npz)")
    parser.add_argument("--force", action="store_true", help="replace the demonstrations already in --out")
    parser.add_argument("--defense", default="goalie", help="the goalie's policy (in-process; the same specs)")
    parser.add_argument(
        "--config", help="TOML file with an [hfo] table (1v1: the policy against --defense; other sizes are refused)"
    )
    parser.add_argument(
        "--connect",
        action="append",
        help="record a seat of a server session instead (zenoh endpoint, e.g. tcp/127.0.0.1:7450; repeatable)",
    )
    parser.add_argument("--server", default="touchline", help="server name (with --connect)")
    parser.add_argument("--match", default="match", help="match name (with --connect)")
    parser.add_argument("--team", default="offense", help="team to join (with --connect)")


def run(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise ConfigError(f"--samples must be >= 1, got {args.samples}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: a file, not a directory of demonstrations")
    if out.exists() and not args.force and not (out.is_dir() and not any(out.iterdir())):
        raise ConfigError(f"{out} exists and is not empty: pass --force to replace what it holds")
    policy = resolve_policy(args.policy)
    started = time.perf_counter()
    if args.connect:
        if args.config:
            raise ConfigError("--config sets the in-process trials; with --connect the server's session decides them")
        from agents.hfo.remote import record_seat

        data = record_seat(
            policy, args.samples, connect=args.connect, server=args.server, match=args.match, team=args.team
        )
    else:
        config = _hfo_config(args.config, args.seed)
        with tqdm(total=args.samples, unit="sample", file=sys.stderr) as bar:
            data = collect(
                config,
                [policy, resolve_policy(args.defense)],
                args.samples,
                on_trial=lambda record: bar.update(min(record.cycles, bar.total - bar.n)),
            )
    data.save(args.out)
    print(
        f"recorded {len(data)} samples in {data.num_trials} trials of {data.meta.get('policy')} to {args.out} "
        f"({time.perf_counter() - started:.1f} s)"
    )
    return 0


def _hfo_config(path: str | None, seed: int | None) -> HFOConfig:
    """The recorded trials: ``[hfo]`` of ``path`` (1v1; ``--samples`` ends the recording, not trials)."""
    table = load_toml(path, tables=("hfo",)).get("hfo", {}) if path else {}
    where = f"{path} [hfo]"
    config = HFOConfig.from_mapping(table, where)
    if (config.offense, config.defense) != (1, 1):
        raise ConfigError(
            f"{where}: offense = {config.offense}, defense = {config.defense}: record plays --policy in the one "
            "offense seat against --defense, the goalie (1v1); leave offense and defense out"
        )
    if "trials" in table:
        raise ConfigError(f"{where}: trials: record stops at --samples; leave trials out")
    return config.replace(seed=seed if seed is not None else table.get("seed", 1))
