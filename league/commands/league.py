"""``touchline league FILE [--resume]``: a season of full matches between teams, home and away,
into a league table with ratings (league.season, docs/MATCHES.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from league import season as seasons
from league.commands import bounded
from league.stats import match_ratings
from sim.params import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="the season TOML file (see docs/MATCHES.md)")
    parser.add_argument("--resume", action="store_true", help="finish a season that was interrupted (same file)")
    parser.add_argument(
        "--workers", type=bounded(0), default=None, help="processes (0: one per core; overrides the file)"
    )
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    season = seasons.load(args.file)
    if args.resume and not season.store.exists():
        raise ConfigError(f"--resume: {season.store} does not exist, nothing to resume (run without --resume)")
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=len(season.fixtures), desc=season.name, unit="match", file=sys.stderr)

    def progress(row, result):
        if bar is not None:
            bar.update(1)
            if result["status"] == "DONE":
                bar.set_postfix_str(f"{row['home']} {result['home_goals']}-{result['away_goals']} {row['away']}")

    if bar is not None and args.resume:
        with seasons.SeasonStore(season.store) as store:
            row = store.db.execute("SELECT id FROM seasons WHERE name = ?", (season.name,)).fetchone()
            if row is not None:
                bar.update(sum(r["status"] == "DONE" for r in store.fixtures(row["id"])))
    summary = seasons.run_season(season, resume=args.resume, workers=args.workers, progress=progress)
    if bar is not None:
        bar.close()
    rows, _ = seasons.results(summary.store, season.name)
    report = write_report(summary.store, season.name)
    entries = seasons.table(rows)
    ratings = report["ratings"]
    if args.json:
        print(json.dumps({"season": season.name, "table": entries, "ratings": ratings, "report": str(report["path"])}))
    else:
        print(seasons.format_table(entries, ratings))
        print(
            f"\n{summary.played} matches played in {summary.seconds:.1f} s; {summary.total} in {summary.store}; "
            f"report: {report['path']}"
        )
    for error in summary.errors:
        print(f"  not played: {error}", file=sys.stderr)
    return 0


def write_report(store: Path, name: str) -> dict:
    """The season's page beside its store: the table with ratings, every result, a plot of points."""
    rows, _ = seasons.results(store, name)
    entries = seasons.table(rows)
    done = [(r["home"], r["away"], r["home_goals"], r["away_goals"]) for r in rows if r["status"] == "DONE"]
    ratings = match_ratings(done) if done else {}
    path = store.with_name(f"{store.stem}_report.md")
    plot = path.with_suffix(".png")
    _plot(entries, ratings, plot)
    lines = [f"# {name}", "", "```", seasons.format_table(entries, ratings), "```", "", "| # | home | score | away |"]
    lines.append("|---|---|---|---|")
    for r in rows:
        score = f"{r['home_goals']}-{r['away_goals']}" if r["status"] == "DONE" else r["status"]
        lines.append(f"| {r['fixture']} | {r['home']} | {score} | {r['away']} |")
    lines += ["", f"![points and ratings]({plot.name})", ""]
    path.write_text("\n".join(lines))
    return {"path": path, "ratings": ratings}


def _plot(entries, ratings, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [e["team"] for e in entries]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.5))
    left.barh(names[::-1], [e["Pts"] for e in entries][::-1], color="#2a7f3f")
    left.set_xlabel("points")
    if ratings:
        values = [ratings[n]["rating"] for n in names]
        low = [ratings[n]["rating"] - ratings[n]["low"] for n in names]
        high = [ratings[n]["high"] - ratings[n]["rating"] for n in names]
        right.errorbar(values[::-1], names[::-1], xerr=[low[::-1], high[::-1]], fmt="o", color="#1f4e9c")
        right.set_xlabel("Bradley-Terry rating (logits), 95% bootstrap interval")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
