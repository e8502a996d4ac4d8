"""Full matches played by teams (sim.match_game, teachers.teams): what each player is told, teams
that break, and whole matches to their end."""

from __future__ import annotations

import numpy as np
import pytest

from sim.actions import Dash
from sim.match import LEFT, RIGHT, MatchRules, PlayMode
from sim.match_game import MatchGame, Move, play_match
from teachers.teams import TEAMS, FormationTeam, make_team

SHORT = MatchRules(half_time=150, nr_extra_halfs=0, kick_off_wait=5)


def test_each_team_sees_the_pitch_in_its_own_frame():
    game = MatchGame(rules=SHORT, seed=3, fullstate=True)
    world = game.match.world
    world.position[0] = (20.0, 5.0)  # the ball in the right team's half
    world.position[1 + 11] = (30.0, 0.0)  # the right team's first player, 10 m behind it (to its goal)
    world.position[1 + 5] = (10.0, -3.0)
    game.perception.update(world)
    left, right = game.views(LEFT), game.views(RIGHT)
    assert np.allclose(left[5].ball, (20.0, 5.0)) and np.allclose(left[5].position, (10.0, -3.0))
    assert np.allclose(right[0].position, (-30.0, 0.0))  # its own goal at x = -52.5 too
    assert np.allclose(right[0].ball, (-20.0, -5.0))
    assert right[0].goalie and right[0].index == 0
    assert abs(right[0].body) < 1e-9  # facing the left goal is facing forward
    assert not left[5].kickable


def test_a_player_is_told_only_what_it_saw():
    game = MatchGame(rules=SHORT, seed=3)
    world = game.match.world
    world.position[0] = (0.0, 0.0)
    world.position[1 + 3] = (-20.0, 0.0)
    world.body_angle[3] = 180.0  # its back to the ball, 20 m away
    game.perception.reset(3)
    game.perception.update(world)
    for _ in range(3):
        game.perception.update(world)
    view = game.views(LEFT)[3]
    assert view.ball is None  # never in its view cone, too far to feel
    facing = game.views(LEFT)[9]
    assert facing.ball is not None  # a forward facing the centre spot sees the ball


def test_a_team_that_raises_or_sends_garbage_plays_noop_and_the_match_goes_on():
    class Broken:
        name = "broken"

        def reset(self, side, players, seed):
            pass

        def act(self, views):
            raise RuntimeError("no")

    class Garbage(Broken):
        def act(self, views):
            return ["kick", Move(float("nan"), 0.0)] + [Dash(float("inf"), 0.0)] * (len(views) - 2)

    record = play_match(Broken(), Garbage(), rules=SHORT, seed=1)
    assert record.calls[-1].mode == PlayMode.TIME_OVER
    assert record.invalid[0] > 0 and record.invalid[1] > 0


def test_a_match_between_formation_teams_is_played_to_its_end():
    record = play_match(make_team("formation"), make_team("formation-weak"), rules=SHORT, seed=2)
    modes = [call.mode for call in record.calls]
    assert modes[0] == PlayMode.KICK_OFF_L and modes[-1] == PlayMode.TIME_OVER
    assert PlayMode.KICK_OFF_R in modes  # the second half's kick-off
    assert PlayMode.PLAY_ON in modes
    summary = record.summary()
    assert summary["left"] == "formation" and summary["right"] == "formation-weak"
    assert summary["cycles"] >= 300 and summary["invalid"] == [0, 0]


def test_the_same_seed_plays_the_same_match():
    first = play_match(make_team("formation"), make_team("formation"), rules=SHORT, seed=5)
    second = play_match(make_team("formation"), make_team("formation"), rules=SHORT, seed=5)
    assert first.score == second.score and [c.__dict__ for c in first.calls] == [c.__dict__ for c in second.calls]


def test_team_names_are_refused_with_the_known_ones():
    with pytest.raises(ValueError, match="formation-strong"):
        make_team("nope")
    assert set(TEAMS) == {"formation", "formation-weak", "formation-strong", "chasers"}
    assert isinstance(make_team("formation-strong"), FormationTeam)
    assert RIGHT == -LEFT
