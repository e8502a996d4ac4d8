"""Evaluation: exactly N seeded trials with noise on, outcome rates with 95% Wilson intervals, and
tests between policies.

Tests between two policies: a chi-square test of independence on the 2 x 4 table of outcome counts
(does the outcome distribution differ?) and a two-sided two-proportion z-test on the goal rate
(pooled variance). Both are on independent trial sets of the same seeds' placements.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np
import torch
from scipy.stats import chi2_contingency

from agents.hfo.rollout import play
from sim.hfo import OUTCOMES, HFOConfig, TrialRecord
from sim.policy import Policy
from sim.stats import outcome_summary, two_proportion_test

#: the league's summary shape; one implementation for every layer
summarize = outcome_summary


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
