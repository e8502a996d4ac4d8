"""Reports: everything is read from the results store (the single source) and written as a terminal
table, a markdown page (optionally HTML) and PNG plots."""

from __future__ import annotations

import base64
import html
import json
import math
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

from league.stats import bootstrap_ratings, pairwise_comparisons, summarize_counts
from league.store import Store
from sim.hfo import OUTCOMES
from sim.params import ConfigError

LABELS = {"GOAL": "Goal", "CAPTURED_BY_DEFENSE": "Defence", "OUT_OF_BOUNDS": "Bounds", "OUT_OF_TIME": "Time"}
ELO_PER_LOGIT = 400 / math.log(10)


@dataclass
class Results:
    store: Path
    tournament: dict
    participants: list[dict]
    pairings: list[dict]
    trials: list[dict]
    statuses: list[dict]

    @property
    def name(self) -> str:
        return self.tournament["name"]


def resolve_store(target: str | Path) -> tuple[Path, str | None]:
    """A tournament file or a store path -> (store path, tournament name or None for the latest)."""
    target = Path(target)
    if target.suffix == ".toml":
        from league.tournament import load

        tournament = load(target)
        return tournament.store, tournament.name
    return target, None


def load_results(target: str | Path, name: str | None = None) -> Results:
    path, file_name = resolve_store(target)
    name = name or file_name
    with Store(path) as store:
        row = store.tournament(name)
        if row is None:
            raise ConfigError(f"{path}: no tournament {name!r} in this store" if name else f"{path}: no tournament yet")
        tid = row["id"]
        return Results(
            store=path,
            tournament=dict(row),
            participants=[dict(r) for r in store.participants(tid)],
            pairings=[dict(r) for r in store.pairings(tid)],
            trials=[dict(r) for r in store.trials(tid)],
            statuses=[dict(r) for r in store.statuses(tid)],
        )


# -- summaries -------------------------------------------------------------------------------------
def counts_summary(outcomes: list[str], cycles: list[int]) -> dict:
    return summarize_counts(Counter(outcomes), sum(cycles))


def analyse(results: Results, *, bootstrap_samples: int = 200) -> dict:
    """Every figure of the report: per pairing and per offense line-up outcome rates with Wilson
    intervals, the goal-rate crosstable, corrected pairwise comparisons, ratings, agent statuses."""
    by_pairing: dict[int, list[dict]] = defaultdict(list)
    for trial in results.trials:
        by_pairing[trial["pairing_id"]].append(trial)
    pairings, offense, games = [], defaultdict(list), []
    crosstable: dict[str, dict[str, dict]] = defaultdict(dict)
    for pairing in results.pairings:
        rows = by_pairing.get(pairing["id"], [])
        summary = counts_summary([r["outcome"] for r in rows], [r["cycles"] for r in rows])
        pairings.append(
            {
                "offense": pairing["offense"],
                "defense": pairing["defense"],
                "status": pairing["status"],
                "detail": pairing["detail"],
                "summary": summary,
            }
        )
        offense[pairing["offense"]].extend(rows)
        goals = summary["outcomes"]["GOAL"]["count"]
        if rows:
            crosstable[pairing["offense"]][pairing["defense"]] = summary["outcomes"]["GOAL"]
            games.append((pairing["offense"], f"{pairing['defense']} (defense)", goals, len(rows)))
    per_offense = {
        name: counts_summary([r["outcome"] for r in rows], [r["cycles"] for r in rows])
        for name, rows in offense.items()
    }
    comparisons = pairwise_comparisons(
        {name: (s["outcomes"]["GOAL"]["count"], s["trials"]) for name, s in per_offense.items() if s["trials"]}
    )
    ratings = bootstrap_ratings(games, samples=bootstrap_samples) if games else {}
    statuses = Counter((s["participant"], s["status"]) for s in results.statuses)
    return {
        "pairings": pairings,
        "offense": per_offense,
        "crosstable": crosstable,
        "comparisons": comparisons,
        "ratings": ratings,
        "statuses": [{"participant": p, "status": s, "count": c} for (p, s), c in sorted(statuses.items())],
    }


def _cell(entry: dict) -> str:
    low, high = entry["ci95"]
    return f"{100 * entry['rate']:5.1f}% [{100 * low:4.1f}, {100 * high:4.1f}]"


def _pairing_rows(analysis: dict) -> list[list[str]]:
    """One row per pairing: the line-ups, trials, each outcome's rate and interval, mean cycles, status."""
    return [
        [
            p["offense"],
            p["defense"],
            str(p["summary"]["trials"]),
            *(_cell(p["summary"]["outcomes"][o.name]) for o in OUTCOMES),
            f"{p['summary']['mean_cycles']:.1f}",
            p["status"],
        ]
        for p in analysis["pairings"]
    ]


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(str(x)) for x in column) for column in zip(header, *rows, strict=True)]
    line = lambda cells: "  ".join(str(c).ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()  # noqa: E731
    return [line(header), "-" * len(line(header)), *(line(r) for r in rows)]


def terminal_text(results: Results, analysis: dict) -> str:
    t = results.tournament
    lines = [
        f"Tournament {t['name']}: {len(results.trials)} trials stored, {t['trials']} per pairing, seed {t['seed']}"
        f" ({results.store})",
        "",
    ]
    header = ["offense", "defense", "trials", *(LABELS[o.name] for o in OUTCOMES), "cycles", "status"]
    lines += _table(header, _pairing_rows(analysis))
    if analysis["ratings"]:
        lines += ["", "Ratings (Bradley-Terry, goals; Elo scale, 95% bootstrap interval)"]
        ranked = sorted(analysis["ratings"].items(), key=lambda kv: -kv[1]["rating"])
        lines += _table(
            ["line-up", "rating", "95% interval"],
            [
                [
                    name,
                    f"{ELO_PER_LOGIT * r['rating']:7.0f}",
                    f"[{ELO_PER_LOGIT * r['low']:.0f}, {ELO_PER_LOGIT * r['high']:.0f}]",
                ]
                for name, r in ranked
            ],
        )
    if analysis["statuses"]:
        lines += [
            "",
            "Agent statuses: "
            + ", ".join(f"{s['participant']} {s['status']} x{s['count']}" for s in analysis["statuses"]),
        ]
    return "\n".join(lines)


def summary_text(target: str | Path, name: str | None = None) -> str:
    results = load_results(target, name)
    return terminal_text(results, analyse(results))


# -- plots -----------------------------------------------------------------------------------------
def _plots(analysis: dict, folder: Path) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    files = {}
    names = list(analysis["offense"])
    if names:
        fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(names) + 2), 4.2))
        width = 0.8 / len(OUTCOMES)
        for k, outcome in enumerate(OUTCOMES):
            entries = [analysis["offense"][n]["outcomes"][outcome.name] for n in names]
            rates = np.array([100 * e["rate"] for e in entries])
            errors = np.array([[100 * (e["rate"] - e["ci95"][0]), 100 * (e["ci95"][1] - e["rate"])] for e in entries]).T
            ax.bar(
                np.arange(len(names)) + (k - 1.5) * width,
                rates,
                width,
                yerr=errors,
                capsize=3,
                label=LABELS[outcome.name],
            )
        ax.set_xticks(np.arange(len(names)), names, rotation=20, ha="right")
        ax.set_ylabel("trials (%)")
        ax.set_ylim(0, 118)
        ax.set_title("Outcomes per offense line-up (95% Wilson intervals)")
        ax.legend(ncol=4, fontsize="small")
        fig.tight_layout()
        fig.savefig(folder / "outcomes.png", dpi=110)
        plt.close(fig)
        files["outcomes"] = "outcomes.png"
    ratings = sorted(analysis["ratings"].items(), key=lambda kv: kv[1]["rating"])
    if ratings:
        fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(ratings) + 1.5))
        values = np.array([ELO_PER_LOGIT * r["rating"] for _, r in ratings])
        low = np.array([ELO_PER_LOGIT * r["low"] for _, r in ratings])
        high = np.array([ELO_PER_LOGIT * r["high"] for _, r in ratings])
        ax.errorbar(values, np.arange(len(ratings)), xerr=[values - low, high - values], fmt="o", capsize=4)
        ax.set_yticks(np.arange(len(ratings)), [name for name, _ in ratings])
        ax.set_xlabel("Bradley-Terry rating (Elo scale)")
        ax.set_title("Ratings with 95% bootstrap intervals")
        ax.grid(axis="x", alpha=0.3)
        fig.tight_layout()
        fig.savefig(folder / "ratings.png", dpi=110)
        plt.close(fig)
        files["ratings"] = "ratings.png"
    table = analysis["crosstable"]
    if table:
        rows = list(table)
        columns = list(dict.fromkeys(d for row in table.values() for d in row))
        grid = np.full((len(rows), len(columns)), np.nan)
        for i, o in enumerate(rows):
            for j, d in enumerate(columns):
                if d in table[o]:
                    grid[i, j] = 100 * table[o][d]["rate"]
        fig, ax = plt.subplots(figsize=(1.4 * len(columns) + 3, 0.6 * len(rows) + 1.8))
        image = ax.imshow(grid, cmap="viridis", vmin=0, vmax=100, aspect="auto")
        for i in range(len(rows)):
            for j in range(len(columns)):
                if not np.isnan(grid[i, j]):
                    ax.text(
                        j,
                        i,
                        f"{grid[i, j]:.1f}%",
                        ha="center",
                        va="center",
                        color="white" if grid[i, j] < 60 else "black",
                    )
        ax.set_xticks(np.arange(len(columns)), columns)
        ax.set_yticks(np.arange(len(rows)), rows)
        ax.set_xlabel("defense")
        ax.set_ylabel("offense")
        ax.set_title("Goal rate, offense x defense")
        fig.colorbar(image, ax=ax, label="goal rate (%)")
        fig.tight_layout()
        fig.savefig(folder / "crosstable.png", dpi=110)
        plt.close(fig)
        files["crosstable"] = "crosstable.png"
    return files


# -- markdown and HTML -------------------------------------------------------------------------------
def _markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in rows)]


def markdown(results: Results, analysis: dict, images: dict[str, str]) -> str:
    t = results.tournament
    spec = json.loads(t["spec"])
    hfo = spec["hfo"]
    lines = [
        f"# Tournament {t['name']}",
        "",
        f"HFO {hfo['offense']}v{hfo['defense']}, {t['trials']} trials per pairing, seed {t['seed']}, "
        f"{len(results.trials)} trials stored in `{results.store}`. Every trial of every pairing uses the same "
        "trial seeds, so line-ups face identical placements.",
        "",
        "## Participants",
        "",
    ]
    lines += _markdown_table(
        ["name", "kind", "source", "roles", "checkpoint SHA-256"],
        [
            [
                p["name"],
                p["kind"],
                f"`{p['source']}`",
                ", ".join(json.loads(p["roles"])),
                (p["checkpoint_hash"] or "")[:16],
            ]
            for p in results.participants
        ],
    )
    lines += ["", "## Outcomes per pairing (95% Wilson intervals)", ""]
    lines += _markdown_table(
        ["offense", "defense", "trials", *(LABELS[o.name] for o in OUTCOMES), "mean cycles", "status"],
        _pairing_rows(analysis),
    )
    if "outcomes" in images:
        lines += ["", f"![outcomes per offense line-up]({images['outcomes']})"]
    if analysis["crosstable"]:
        lines += ["", "## Crosstable: goal rate, offense x defense", ""]
        columns = list(dict.fromkeys(d for row in analysis["crosstable"].values() for d in row))
        lines += _markdown_table(
            ["offense \\ defense", *columns],
            [[o, *(_cell(row[d]) if d in row else "" for d in columns)] for o, row in analysis["crosstable"].items()],
        )
        if "crosstable" in images:
            lines += ["", f"![crosstable]({images['crosstable']})"]
    if analysis["comparisons"]:
        lines += [
            "",
            "## Pairwise comparisons of goal rates",
            "",
            "Two-sided pooled two-proportion z-tests over all of each offense line-up's trials; p-values "
            "adjusted with Holm-Bonferroni over all pairs.",
            "",
        ]
        lines += _markdown_table(
            ["a", "b", "goal rate a", "goal rate b", "z", "p", "p (Holm)", "at 5%"],
            [
                [
                    c["a"],
                    c["b"],
                    f"{100 * c['rate_a']:.1f}%",
                    f"{100 * c['rate_b']:.1f}%",
                    f"{c['z']:.2f}",
                    f"{c['p']:.3g}",
                    f"{c['p_adjusted']:.3g}",
                    "different" if c["p_adjusted"] < 0.05 else "not shown different",
                ]
                for c in analysis["comparisons"]
            ],
        )
    if analysis["ratings"]:
        lines += [
            "",
            "## Ratings",
            "",
            "Bradley-Terry strengths fitted to goals (an offense line-up wins a trial by scoring), on the Elo "
            "scale, with 95% percentile bootstrap intervals (each pairing's trials resampled).",
            "",
        ]
        ranked = sorted(analysis["ratings"].items(), key=lambda kv: -kv[1]["rating"])
        lines += _markdown_table(
            ["line-up", "rating", "95% interval"],
            [
                [
                    n,
                    f"{ELO_PER_LOGIT * r['rating']:.0f}",
                    f"[{ELO_PER_LOGIT * r['low']:.0f}, {ELO_PER_LOGIT * r['high']:.0f}]",
                ]
                for n, r in ranked
            ],
        )
        if "ratings" in images:
            lines += ["", f"![ratings]({images['ratings']})"]
    lines += ["", "## Agent statuses", ""]
    if analysis["statuses"]:
        lines += _markdown_table(
            ["participant", "status", "count"],
            [[s["participant"], s["status"], str(s["count"])] for s in analysis["statuses"]],
        )
        failed = [p for p in analysis["pairings"] if p["status"] not in ("DONE", "PENDING")]
        for p in failed:
            lines.append(f"\n- {p['offense']} v {p['defense']}: {p['status']}: {p['detail'] or ''}".rstrip())
    else:
        lines.append("No TIMEOUT, ERROR or INVALID statuses were recorded.")
    lines += [
        "",
        "## Replays",
        "",
        "Every trial's match log is referenced from the store; open one with "
        f"`touchline replay {results.store} --pairing OFFENSE --trial K`.",
        "",
    ]
    return "\n".join(lines)


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #2a6f3f; padding-bottom: .2em; }
h2 { margin-top: 1.6em; color: #2a6f3f; }
table { border-collapse: collapse; margin: .8em 0; font-size: 90%; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
th { background: #eef4ef; }
tr:nth-child(even) td { background: #fafafa; }
code { font-family: ui-monospace, monospace; background: #f2f2f2; padding: 0 .25em; border-radius: 3px; }
img { max-width: 100%; }
"""


def _data_uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _html(markdown_text: str, title: str) -> str:
    """One self-contained page: the markdown rendered by Python-Markdown (tables, code spans), with
    the stylesheet inline. Raw HTML in the text (a participant named ``<b>``) is shown, not run."""
    import markdown as markdown_lib

    renderer = markdown_lib.Markdown(extensions=["tables"], output_format="html")
    renderer.preprocessors.deregister("html_block")
    renderer.inlinePatterns.deregister("html")
    body = renderer.convert(markdown_text)
    return (
        f'<!doctype html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )


def write_report(
    target: str | Path,
    out: str | Path | None = None,
    *,
    html_page: bool = False,
    name: str | None = None,
    bootstrap_samples: int = 200,
) -> tuple[Path, str]:
    """Write report.md (and report.html, one file with the plots embedded), outcomes.png, ratings.png and
    crosstable.png; returns the markdown path and the terminal text."""
    results = load_results(target, name)
    analysis = analyse(results, bootstrap_samples=bootstrap_samples)
    folder = Path(out) if out else results.store.parent / f"{results.store.stem}-report"
    folder.mkdir(parents=True, exist_ok=True)
    images = _plots(analysis, folder)
    text = markdown(results, analysis, images)
    path = folder / "report.md"
    path.write_text(text)
    if html_page:
        embedded = {key: _data_uri(folder / file) for key, file in images.items()}
        page = _html(markdown(results, analysis, embedded), f"Tournament {results.name}")
        (folder / "report.html").write_text(page)
    (folder / "analysis.json").write_text(json.dumps(analysis, indent=1))
    return path, terminal_text(results, analysis)


__all__ = ["Results", "analyse", "load_results", "summary_text", "terminal_text", "write_report"]
