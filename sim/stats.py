"""Outcome statistics every layer reports with: rates with 95% Wilson intervals, mean cycles.

In ``sim`` so that agents and the league share one implementation (imports go sim <- agents <- league).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping

from scipy.stats import binomtest, norm

from sim.hfo import OUTCOMES, TrialRecord


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (scipy's implementation); (0, 1) for no trials."""
    if trials == 0:
        return 0.0, 1.0
    interval = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return float(interval.low), float(interval.high)


def summarize_counts(counts: Mapping[str, int], total_cycles: float) -> dict:
    """``{"trials", "mean_cycles", "outcomes": {NAME: {"count", "rate", "ci95"}}}`` from outcome
    counts keyed by outcome name."""
    total = sum(counts.get(outcome.name, 0) for outcome in OUTCOMES)
    summary = {"trials": total, "mean_cycles": total_cycles / total if total else 0.0, "outcomes": {}}
    for outcome in OUTCOMES:
        count = counts.get(outcome.name, 0)
        low, high = wilson_interval(count, total)
        summary["outcomes"][outcome.name] = {
            "count": count,
            "rate": count / total if total else 0.0,
            "ci95": [low, high],
        }
    return summary


def outcome_summary(records: Iterable[TrialRecord]) -> dict:
    """``summarize_counts`` of a set of trial records."""
    records = list(records)
    return summarize_counts(Counter(record.outcome.name for record in records), sum(r.cycles for r in records))


def difference_interval(
    successes_a: int, trials_a: int, successes_b: int, trials_b: int, confidence: float = 0.95
) -> tuple[float, float]:
    """Newcombe's hybrid score interval (his method 10, from the two Wilson intervals) for the
    difference of proportions b - a; (-1, 1) when either side has no trials."""
    if min(trials_a, trials_b) == 0:
        return -1.0, 1.0
    pa, pb = successes_a / trials_a, successes_b / trials_b
    low_a, high_a = wilson_interval(successes_a, trials_a, confidence)
    low_b, high_b = wilson_interval(successes_b, trials_b, confidence)
    difference = pb - pa
    low = difference - math.sqrt((pb - low_b) ** 2 + (high_a - pa) ** 2)
    high = difference + math.sqrt((high_b - pb) ** 2 + (pa - low_a) ** 2)
    return float(low), float(high)


def two_proportion_test(successes_a: int, trials_a: int, successes_b: int, trials_b: int) -> tuple[float, float]:
    """The pooled two-proportion z-test (two-sided): returns (z, p-value). Equivalent to a chi-square
    test of the 2x2 table without continuity correction."""
    if min(trials_a, trials_b) == 0:
        return 0.0, 1.0
    pooled = (successes_a + successes_b) / (trials_a + trials_b)
    spread = math.sqrt(pooled * (1 - pooled) * (1 / trials_a + 1 / trials_b))
    if spread == 0.0:
        return 0.0, 1.0
    z = (successes_a / trials_a - successes_b / trials_b) / spread
    return float(z), float(2 * norm.sf(abs(z)))
