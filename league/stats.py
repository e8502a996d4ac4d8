"""Outcome statistics: rates with Wilson intervals, tables a person can read."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import minimize
from scipy.stats import false_discovery_control

from sim.hfo import OUTCOMES
from sim.stats import outcome_summary, summarize_counts, two_proportion_test, wilson_interval

__all__ = [
    "adjust_pvalues",
    "bootstrap_ratings",
    "bradley_terry",
    "match_ratings",
    "format_table",
    "outcome_summary",
    "pairwise_comparisons",
    "summarize_counts",
    "two_proportion_test",
    "wilson_interval",
]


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
        lines.append(
            f"{name:<22} {summary['trials']:>6}  "
            + "  ".join(f"{c:<26}" for c in cells)
            + f"  {summary['mean_cycles']:8.1f}"
        )
    return "\n".join(lines)


# -- comparisons ----------------------------------------------------------------------------------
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
        for b in names[i + 1 :]:
            (ga, na), (gb, nb) = goals[a], goals[b]
            z, p = two_proportion_test(ga, na, gb, nb)
            rows.append(
                {"a": a, "b": b, "rate_a": ga / na if na else 0.0, "rate_b": gb / nb if nb else 0.0, "z": z, "p": p}
            )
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


def bootstrap_ratings(
    games: Sequence[tuple[str, str, int, int]], *, samples: int = 200, seed: int = 0, confidence: float = 0.95
) -> dict[str, dict]:
    """Bradley-Terry ratings with percentile bootstrap intervals: each sample redraws every
    pairing's trials with replacement (a binomial draw of its goals) and refits."""
    estimate = bradley_terry(games)
    rng = np.random.default_rng(seed)
    draws = {name: [] for name in estimate}
    for _ in range(samples):
        resampled = [(o, d, int(rng.binomial(n, w / n)) if n else 0, n) for o, d, w, n in games]
        for name, value in bradley_terry(resampled).items():
            draws[name].append(value)
    return _with_intervals(estimate, draws, confidence)


def _with_intervals(estimate: dict[str, float], draws: dict[str, list[float]], confidence: float) -> dict[str, dict]:
    """Each rating with the percentile interval of its bootstrap draws."""
    tail = (1 - confidence) / 2
    return {
        name: {
            "rating": estimate[name],
            "low": float(np.quantile(draws[name], tail)),
            "high": float(np.quantile(draws[name], 1 - tail)),
        }
        for name in estimate
    }


def match_ratings(
    matches: Sequence[tuple[str, str, int, int]], *, samples: int = 200, seed: int = 0, confidence: float = 0.95
) -> dict[str, dict]:
    """Bradley-Terry strengths from full matches, ``(home, away, home_goals, away_goals)`` rows: a
    win counts as two half-games won, a draw as one of two (a draw as half a win), and the
    intervals are percentile bootstrap over the matches (each sample redraws the season's matches
    with replacement and refits)."""

    def games(rows):
        out = []
        for home, away, hg, ag in rows:
            out.append((home, away, 2 if hg > ag else 1 if hg == ag else 0, 2))
        return out

    rows = list(matches)
    estimate = bradley_terry(games(rows))
    rng = np.random.default_rng(seed)
    draws = {name: [] for name in estimate}
    for _ in range(samples):
        sample = [rows[k] for k in rng.integers(len(rows), size=len(rows))]
        fitted = bradley_terry(games(sample))
        for name in estimate:
            draws[name].append(fitted.get(name, 0.0))
    return _with_intervals(estimate, draws, confidence)
