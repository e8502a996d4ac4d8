"""Touchline's match referees against rcssserver's: every call of three recorded agent2d matches
(tests/golden/matches, ``python -m sim.reference.record_match``), replayed show by show
(``sim.reference.referee_check``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.match import PlayMode
from sim.reference.referee_check import check

GOLDEN = Path(__file__).parent / "golden" / "matches"
FULL_MATCHES = ["match_1.npz", "match_2.npz", "match_3.npz"]


@pytest.fixture(scope="module")
def reports():
    return {name: check(GOLDEN / name) for name in FULL_MATCHES}


@pytest.mark.parametrize("name", FULL_MATCHES)
def test_every_call_of_a_real_match_is_made_as_rcssserver_made_it(reports, name):
    report = reports[name]
    assert report.mismatches == []
    # every show is either judged or left open for a reason the log cannot settle
    assert report.judged + report.open == report.shows - 1
    assert report.open < report.judged / 100
    assert report.ball_checked >= 20  # the ball put where rcssserver put it, at those calls


def test_the_recorded_matches_exercise_the_rules(reports):
    made = set()
    for report in reports.values():
        made |= {mode for mode, count in report.agreed.items() if count}
    for mode in (
        PlayMode.KICK_OFF_L,
        PlayMode.KICK_OFF_R,
        PlayMode.KICK_IN_L,
        PlayMode.CORNER_KICK_R,
        PlayMode.GOAL_KICK_R,
        PlayMode.AFTER_GOAL_L,
        PlayMode.AFTER_GOAL_R,
        PlayMode.FOUL_CHARGE_L,
        PlayMode.FREE_KICK_R,
        PlayMode.BACK_PASS_L,
        PlayMode.OFFSIDE_L,
        PlayMode.INDIRECT_FREE_KICK_R,
        PlayMode.TIME_OVER,
    ):
        assert mode in made, mode.log_name
