"""``touchline tournament FILE [--resume]``: run an HFO tournament into its results store."""

from __future__ import annotations

import argparse
import sys

from league import tournament as tournament_file
from league.runner import run_tournament


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="the tournament TOML file (see docs/LEAGUE.md)")
    parser.add_argument("--resume", action="store_true", help="finish a run that was interrupted (same file)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (overrides [execution])")
    parser.add_argument("--backend", choices=("process", "ray"), default=None, help="overrides [execution] backend")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-report", action="store_true", help="do not print the report table at the end")


def run(args: argparse.Namespace) -> int:
    tournament = tournament_file.load(args.file)
    summary = run_tournament(tournament, resume=args.resume, progress=not args.no_progress,
                             workers=args.workers, backend=args.backend)
    print(f"{tournament.name}: {summary.played} trials played in {summary.seconds:.1f} s, {summary.total} stored "
          f"in {summary.store}", file=sys.stderr)
    for name in summary.failed_pairings:
        print(f"  skipped pairing: {name} (see the agent statuses in the report)", file=sys.stderr)
    if not args.no_report:
        from league.report import summary_text

        print(summary_text(summary.store, tournament.name))
    return 0
