"""Outcome statistics: rates with Wilson intervals, tables a person can read."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.optimize import minimize
from scipy.stats import binomtest, false_discovery_control, norm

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


# -- comparisons ----------------------------------------------------------------------------------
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
    return z, float(2 * norm.sf(abs(z)))


def adjust_pvalues(pvalues: Sequence[float], method: str = "holm") -> list[float]:
    """p-values corrected for multiple comparisons: ``holm`` (Holm-Bonferroni, controls the
    family-wise error rate) or ``bh`` (Benjamini-Hochberg false discovery rate, scipy's)."""
    values = np.asarray(pvalues, dtype=float)
    if values.size == 0:
        return []
    if method == "bh":
        return [float(v) for v in false_discovery_control(values, method="bh")]
    if method != "holm":
        raise ValueError(f"method must be 'holm' or 'bh', got {method!r}")
    order = np.argsort(values)
    scaled = values[order] * (values.size - np.arange(values.size))
    adjusted = np.minimum(np.maximum.accumulate(scaled), 1.0)
    out = np.empty_like(adjusted)
    out[order] = adjusted
    return [float(v) for v in out]


def pairwise_comparisons(goals: dict[str, tuple[int, int]], method: str = "holm") -> list[dict]:
    """Every pair of line-ups compared on goal rate: ``goals`` maps a name to (goals, trials)."""
    names = list(goals)
    rows = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            (ga, na), (gb, nb) = goals[a], goals[b]
            z, p = two_proportion_test(ga, na, gb, nb)
            rows.append({"a": a, "b": b, "rate_a": ga / na if na else 0.0, "rate_b": gb / nb if nb else 0.0,
                         "z": z, "p": p})
    for row, adjusted in zip(rows, adjust_pvalues([r["p"] for r in rows], method), strict=True):
        row["p_adjusted"] = adjusted
    return rows


# -- ratings --------------------------------------------------------------------------------------
def bradley_terry(games: Sequence[tuple[str, str, int, int]], prior: float = 0.01) -> dict[str, float]:
    """Bradley-Terry strengths from (offense, defense, offense wins, games) rows, where an offense
    win is a goal: P(goal) = 1 / (1 + exp(rating_defense - rating_offense)). A small Gaussian prior
    (``prior`` is its precision) keeps ratings finite for perfect records and fixes the scale's
    origin at 0. Ratings are in logits; multiply by 400 / ln 10 for Elo points."""
    names = sorted({g[0] for g in games} | {g[1] for g in games})
    index = {name: i for i, name in enumerate(names)}
    attack = np.array([index[g[0]] for g in games])
    defend = np.array([index[g[1]] for g in games])
    wins = np.array([g[2] for g in games], dtype=float)
    count = np.array([g[3] for g in games], dtype=float)

    def loss(r):
        margin = r[attack] - r[defend]
        log_p, log_q = -np.logaddexp(0, -margin), -np.logaddexp(0, margin)
        value = -(wins * log_p + (count - wins) * log_q).sum() + 0.5 * prior * (r @ r)
        residual = wins - count * np.exp(log_p)
        gradient = prior * r
        np.add.at(gradient, attack, -residual)
        np.add.at(gradient, defend, residual)
        return value, gradient

    result = minimize(loss, np.zeros(len(names)), jac=True, method="L-BFGS-B")
    return {name: float(result.x[index[name]]) for name in names}


def bootstrap_ratings(games: Sequence[tuple[str, str, int, int]], *, samples: int = 200, seed: int = 0,
                      confidence: float = 0.95) -> dict[str, dict]:
    """Bradley-Terry ratings with percentile bootstrap intervals: each sample redraws every
    pairing's trials with replacement (a binomial draw of its goals) and refits."""
    estimate = bradley_terry(games)
    rng = np.random.default_rng(seed)
    draws = {name: [] for name in estimate}
    for _ in range(samples):
        resampled = [(o, d, int(rng.binomial(n, w / n)) if n else 0, n) for o, d, w, n in games]
        for name, value in bradley_terry(resampled).items():
            draws[name].append(value)
    tail = (1 - confidence) / 2
    return {name: {"rating": estimate[name], "low": float(np.quantile(draws[name], tail)),
                   "high": float(np.quantile(draws[name], 1 - tail))} for name in estimate}
