"""``touchline report TOURNAMENT_OR_DB``: print the summary table and write the report with plots."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", help="a tournament TOML file or its results store (.sqlite)")
    parser.add_argument("--out", help="report folder (default: <store>-report beside the store)")
    parser.add_argument("--html", action="store_true", help="also write report.html")
    parser.add_argument("--name", help="the tournament's name, when a store holds several")
    parser.add_argument("--bootstrap", type=int, default=200, help="bootstrap samples for rating intervals")


def run(args: argparse.Namespace) -> int:
    from league.report import write_report

    path, text = write_report(
        args.target, args.out, html_page=args.html, name=args.name, bootstrap_samples=args.bootstrap
    )
    print(text)
    print(f"\nreport: {path}" + (f" and {path.with_suffix('.html')}" if args.html else ""))
    return 0
