"""Outcome statistics: rates with Wilson intervals, tables a person can read."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable

from scipy.stats import binomtest

from sim.hfo import OUTCOMES, TrialRecord


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (scipy's implementation)."""
    if trials == 0:
        return 0.0, 1.0
    interval = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return float(interval.low), float(interval.high)


def outcome_summary(records: Iterable[TrialRecord]) -> dict:
    """Counts, rates with 95% Wilson intervals and mean cycles of a set of trials."""
    records = list(records)
    counts = Counter(record.outcome.name for record in records)
    total = len(records)
    summary = {"trials": total, "mean_cycles": (sum(r.cycles for r in records) / total) if total else 0.0,
               "outcomes": {}}
    for outcome in OUTCOMES:
        count = counts.get(outcome.name, 0)
        low, high = wilson_interval(count, total)
        summary["outcomes"][outcome.name] = {"count": count, "rate": count / total if total else 0.0,
                                             "ci95": [low, high]}
    return summary


def format_table(rows: list[tuple[str, dict]]) -> str:
    """A plain-text table: one row per named summary, the four outcome rates with intervals."""
    header = f"{'policy':<22} {'trials':>6}  " + "  ".join(f"{o.name:<26}" for o in OUTCOMES) + "  mean cycles"
    lines = [header, "-" * len(header)]
    for name, summary in rows:
        cells = []
        for outcome in OUTCOMES:
            entry = summary["outcomes"][outcome.name]
            low, high = entry["ci95"]
            cells.append(f"{100 * entry['rate']:6.2f}% [{100 * low:5.1f}, {100 * high:5.1f}]   ")
        lines.append(f"{name:<22} {summary['trials']:>6}  " + "  ".join(f"{c:<26}" for c in cells)
                     + f"  {summary['mean_cycles']:8.1f}")
    return "\n".join(lines)
