"""``touchline tournament FILE [--resume]``: run an HFO tournament into its results store.

``touchline tournament --default`` runs configs/tournaments/default.toml (the README's main
command): it trains the learned agents on first use, finishes whatever a previous run left
(a completed run plays nothing), writes the report and says where the report and replays are.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from league import tournament as tournament_file
from league.commands import bounded
from league.runner import run_tournament
from sim.params import ConfigError

DEFAULT_FILE = Path(__file__).resolve().parents[2] / "configs" / "tournaments" / "default.toml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", nargs="?", help="the tournament TOML file (see docs/LEAGUE.md)")
    parser.add_argument(
        "--default",
        action="store_true",
        help=f"run the default tournament ({os.path.relpath(DEFAULT_FILE)}), resuming a stored run",
    )
    parser.add_argument("--resume", action="store_true", help="finish a run that was interrupted (same file)")
    parser.add_argument(
        "--workers", type=bounded(0), default=None, help="worker processes, 0: one per CPU core (overrides [execution])"
    )
    parser.add_argument("--backend", choices=("process", "ray"), default=None, help="overrides [execution] backend")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-report", action="store_true", help="do not print the report table at the end")


def run(args: argparse.Namespace) -> int:
    if args.default == bool(args.file):
        print("touchline tournament: give a tournament FILE or --default (not both)", file=sys.stderr)
        return 2
    path = DEFAULT_FILE if args.default else args.file
    tournament = tournament_file.load(path)
    if args.resume and not args.default:
        _check_resumable(tournament)
    summary = run_tournament(
        tournament,
        resume=args.resume or args.default,
        progress=not args.no_progress,
        workers=args.workers,
        backend=args.backend,
    )
    print(
        f"{tournament.name}: {summary.played} trials played in {summary.seconds:.1f} s, {summary.total} stored "
        f"in {summary.store}",
        file=sys.stderr,
    )
    for name in summary.failed_pairings:
        print(f"  skipped pairing: {name} (see the agent statuses in the report)", file=sys.stderr)
    if args.no_report:
        return 0
    from league.report import write_report

    report, text = write_report(summary.store, name=tournament.name)
    print(text)
    shown = os.path.relpath(path)
    print(f"\nreport: {report}")
    if tournament.match_logs:
        print(
            f"replays: match logs in {tournament.log_dir}; open one with `touchline replay {shown} --pairing "
            f"{tournament.pairings()[0].offense.name} --trial 0` (add --save FILE.rrd to write a file)"
        )
    return 0


def _check_resumable(tournament) -> None:
    """``--resume`` needs a store holding this tournament: a missing or empty one is refused (a
    mistyped path would otherwise start afresh), one that holds it without any trial yet is said."""
    from league.store import Store

    store_path, name = tournament.store, tournament.name
    start = "run without --resume to start the tournament"
    if not store_path.exists():
        raise ConfigError(f"--resume: {store_path} does not exist, nothing to resume ({start})")
    if store_path.stat().st_size == 0:
        raise ConfigError(f"--resume: {store_path} is empty, nothing to resume (remove it and {start})")
    with Store(store_path) as store:
        row = store.tournament(name)
        if row is None:
            raise ConfigError(f"--resume: {store_path} holds no tournament {name!r}, nothing to resume ({start})")
        if not store.trials(row["id"]):
            print(
                f"touchline tournament: {store_path} holds tournament {name!r} but no trial yet: starting from "
                "its first trial",
                file=sys.stderr,
            )
