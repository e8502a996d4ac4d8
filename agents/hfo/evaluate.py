"""Evaluation: exactly N seeded trials with noise on, outcome rates with 95% Wilson intervals, and
tests between policies.

Tests between two policies: a chi-square test of independence on the 2 x 4 table of outcome counts
(does the outcome distribution differ?) and a two-sided two-proportion z-test on the goal rate
(pooled variance). Both are on independent trial sets of the same seeds' placements.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Sequence

import numpy as np
import torch
from scipy.stats import binomtest, chi2_contingency, norm

from agents.hfo.rollout import play
from sim.hfo import OUTCOMES, HFOConfig, TrialRecord
from sim.policy import Policy


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    if trials == 0:
        return 0.0, 1.0
    interval = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return float(interval.low), float(interval.high)


def summarize(records: Sequence[TrialRecord]) -> dict:
    """Counts, rates, 95% Wilson intervals and mean cycles (the shape of
    ``league.stats.outcome_summary``)."""
    counts = Counter(record.outcome.name for record in records)
    total = len(records)
    summary = {
        "trials": total,
        "mean_cycles": (sum(r.cycles for r in records) / total) if total else 0.0,
        "outcomes": {},
    }
    for outcome in OUTCOMES:
        count = counts.get(outcome.name, 0)
        low, high = wilson_interval(count, total)
        summary["outcomes"][outcome.name] = {
            "count": count,
            "rate": count / total if total else 0.0,
            "ci95": [low, high],
        }
    return summary


def evaluate(
    policy: Policy,
    opponents: Sequence[Policy],
    config: HFOConfig,
    *,
    slots: int = 500,
    on_trial: Callable[[TrialRecord], None] | None = None,
) -> dict:
    """Play exactly ``config.trials`` trials with ``policy`` in seat 0 (the offense) against
    ``opponents``; returns the summary with ``seconds`` and ``records``."""
    torch.set_num_threads(1)  # one thread: batches are small and the machine is shared
    started = time.perf_counter()
    result = play(config, [policy, *opponents], slots=slots, on_trial=on_trial)
    seconds = time.perf_counter() - started
    summary = summarize(result.records)
    summary["seconds"] = round(seconds, 3)
    summary["cycles_per_second"] = round(sum(r.cycles for r in result.records) / max(seconds, 1e-9))
    summary["seed"] = config.seed
    summary["records"] = result.records
    return summary


def two_proportion_test(successes_a: int, trials_a: int, successes_b: int, trials_b: int) -> tuple[float, float]:
    """Two-sided z-test of equal proportions with a pooled variance: ``(z, p)``."""
    if trials_a == 0 or trials_b == 0:
        return 0.0, 1.0
    pooled = (successes_a + successes_b) / (trials_a + trials_b)
    spread = math.sqrt(pooled * (1 - pooled) * (1 / trials_a + 1 / trials_b))
    if spread == 0:
        return 0.0, 1.0
    z = (successes_a / trials_a - successes_b / trials_b) / spread
    return float(z), float(2 * norm.sf(abs(z)))


def outcome_test(summary_a: dict, summary_b: dict) -> tuple[float, float]:
    """Chi-square test of independence on the outcome counts: ``(chi2, p)``. Outcomes that neither
    policy produced are left out; identical single-outcome tables give p = 1."""
    table = np.array([[s["outcomes"][o.name]["count"] for o in OUTCOMES] for s in (summary_a, summary_b)])
    table = table[:, table.sum(axis=0) > 0]
    if table.shape[1] < 2:
        return 0.0, 1.0
    statistic, p, _, _ = chi2_contingency(table, correction=False)
    return float(statistic), float(p)


def compare(named: Sequence[tuple[str, dict]], reference: int | None = 0) -> list[dict]:
    """Tests between policies: each against ``named[reference]``, or every pair if ``reference``
    is None."""
    pairs = (
        [(reference, k) for k in range(len(named)) if k != reference]
        if reference is not None
        else [(a, b) for a in range(len(named)) for b in range(a + 1, len(named))]
    )
    rows = []
    for a, b in pairs:
        (name_a, sa), (name_b, sb) = named[a], named[b]
        chi2, p_outcomes = outcome_test(sa, sb)
        z, p_goal = two_proportion_test(
            sa["outcomes"]["GOAL"]["count"], sa["trials"], sb["outcomes"]["GOAL"]["count"], sb["trials"]
        )
        rows.append(
            {
                "a": name_a,
                "b": name_b,
                "goal_difference": sb["outcomes"]["GOAL"]["rate"] - sa["outcomes"]["GOAL"]["rate"],
                "chi2": chi2,
                "p_outcomes": p_outcomes,
                "z_goal": z,
                "p_goal": p_goal,
            }
        )
    return rows


def format_comparisons(rows: list[dict]) -> str:
    header = f"{'A':<22} {'B':<22} {'goal B-A':>9} {'chi2':>8} {'p (outcomes)':>13} {'z (goal)':>9} {'p (goal)':>10}"
    lines = [header, "-" * len(header)]
    for row in rows:
        lines.append(
            f"{row['a']:<22} {row['b']:<22} {100 * row['goal_difference']:+8.2f}% {row['chi2']:8.2f} "
            f"{row['p_outcomes']:13.3g} {row['z_goal']:9.2f} {row['p_goal']:10.3g}"
        )
    return "\n".join(lines)
