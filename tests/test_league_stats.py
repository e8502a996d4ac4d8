"""Statistics against scipy and known cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2_contingency, false_discovery_control, norm

from league.stats import adjust_pvalues, bootstrap_ratings, bradley_terry, two_proportion_test, wilson_interval
from sim.stats import difference_interval


def test_wilson_interval_matches_the_closed_form():
    for successes, trials in [(45, 100), (0, 20), (20, 20), (444, 1000)]:
        p, z = successes / trials, norm.ppf(0.975)
        centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
        half = z / (1 + z * z / trials) * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
        low, high = wilson_interval(successes, trials)
        assert low == pytest.approx(max(0.0, centre - half), abs=1e-12)
        assert high == pytest.approx(min(1.0, centre + half), abs=1e-12)


def test_two_proportion_test_equals_scipy_chi_square():
    for a, na, b, nb in [(45, 100, 30, 100), (444, 1000, 388, 1000), (3, 50, 9, 60)]:
        z, p = two_proportion_test(a, na, b, nb)
        chi2, p_scipy, _, _ = chi2_contingency([[a, na - a], [b, nb - b]], correction=False)
        assert p == pytest.approx(p_scipy, rel=1e-9)
        assert z * z == pytest.approx(chi2, rel=1e-9)
        assert (z > 0) == (a / na > b / nb)


def test_difference_interval_is_newcombes_method_10():
    # Newcombe (1998), "Interval estimation for the difference between independent proportions",
    # example (a): 56/70 against 48/80, method 10 gives 0.0524 to 0.3339
    low, high = difference_interval(48, 80, 56, 70)
    assert (low, high) == pytest.approx((0.0524, 0.3339), abs=5e-5)
    assert difference_interval(56, 70, 48, 80) == pytest.approx((-high, -low))
    # more trials, a narrower interval around the same difference
    narrow = difference_interval(480, 800, 560, 700)
    assert low < narrow[0] < 0.2 < narrow[1] < high


def test_holm_known_case_and_bh_is_scipys():
    assert adjust_pvalues([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    values = [0.001, 0.2, 0.04, 0.03, 0.9]
    assert adjust_pvalues(values, "bh") == pytest.approx(list(false_discovery_control(values)))
    with pytest.raises(ValueError):
        adjust_pvalues(values, "sidak")


def test_bradley_terry_recovers_logit_differences():
    games = [("a", "keeper", 450, 1000), ("b", "keeper", 300, 1000), ("c", "keeper", 700, 1000)]
    ratings = bradley_terry(games)
    logit = lambda p: math.log(p / (1 - p))  # noqa: E731
    assert ratings["a"] - ratings["b"] == pytest.approx(logit(0.45) - logit(0.30), abs=1e-3)
    assert ratings["c"] - ratings["keeper"] == pytest.approx(logit(0.7), abs=1e-2)


def test_bootstrap_intervals_cover_the_estimate_and_shrink_with_more_trials():
    small = bootstrap_ratings([("a", "k", 9, 20), ("b", "k", 6, 20)], samples=100, seed=1)
    large = bootstrap_ratings([("a", "k", 450, 1000), ("b", "k", 300, 1000)], samples=100, seed=1)
    for table in (small, large):
        for entry in table.values():
            assert entry["low"] <= entry["rating"] <= entry["high"]
    width = lambda t: t["a"]["high"] - t["a"]["low"]  # noqa: E731
    assert width(large) < width(small) / 3
    assert np.isfinite([v["rating"] for v in bootstrap_ratings([("a", "k", 0, 10)], samples=20).values()]).all()
