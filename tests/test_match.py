"""A full match's rules (sim.match): the calls a RoboCup user relies on, each played out on the engine
with real commands (the rules themselves are checked against rcssserver's calls in
tests/test_match_referee.py)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.actions import ActionType
from sim.config import ConfigError
from sim.match import LEFT, RIGHT, Match, MatchRules, PlayMode

M = PlayMode
NOOP = (ActionType.NOOP, 0.0, 0.0)


def noops(match: Match) -> np.ndarray:
    return np.array([NOOP] * match.num_players, dtype=np.float64)


def in_play(match: Match, ball, players: dict[int, tuple[float, float, float]], ball_velocity=(0.0, 0.0)) -> None:
    """Play on with the ball at ``ball`` and the named seats at ``(x, y, body)``; the others out
    of the way, along the touch line in the left half."""
    match.mode = M.PLAY_ON
    match.time = 10
    world = match.world
    for seat in range(match.num_players):
        world.position[seat + 1] = (-45.0 + 2.0 * seat, -33.0)
        world.velocity[seat + 1] = 0.0
    for seat, (x, y, body) in players.items():
        world.position[seat + 1] = (x, y)
        world.body_angle[seat] = body
    world.position[0] = ball
    world.velocity[0] = ball_velocity


def kick(match: Match, seat: int, power: float, direction: float) -> None:
    commands = noops(match)
    commands[seat] = (ActionType.KICK, power, direction)
    match.step(commands)


def run(match: Match, cycles: int) -> None:
    for _ in range(cycles):
        match.step(noops(match))


def test_a_match_kicks_off_after_the_wait_and_a_kick_starts_play():
    match = Match(rules=MatchRules(kick_off_wait=5), deterministic=True)
    assert match.mode == M.BEFORE_KICK_OFF
    assert match.move(1, -10.0, 5.0)  # teams place themselves before the kick-off
    assert np.allclose(match.player(1), (-10.0, 5.0))
    assert match.move(11 + 1, -10.0, 5.0)  # the right team's frame: its own goal is at -52.5 too
    assert np.allclose(match.player(12), (10.0, -5.0))
    run(match, 5)
    assert match.mode == M.KICK_OFF_L and match.time == 0
    assert not match.move(1, -20.0, 0.0)  # no more moves once the kick-off is given
    match.world.position[1 + 9] = (-0.5, 0.0)
    match.world.body_angle[9] = 0.0
    kick(match, 9, 50.0, 0.0)
    assert match.mode == M.PLAY_ON and match.time == 1
    assert match.calls[-1].mode == M.PLAY_ON


def test_the_side_that_last_touched_the_ball_over_the_touch_line_loses_the_kick_in():
    match = Match(deterministic=True)
    in_play(match, (10.0, 33.0), {3: (9.5, 33.0, 90.0)})
    kick(match, 3, 100.0, 0.0)
    run(match, 3)
    assert match.mode == M.KICK_IN_R
    assert abs(match.ball[1]) == 34.0  # on the touch line, where it went out
    assert match.kick_off_side == RIGHT
    run(match, 1)
    # the left team is kept 9.15 m from the ball while the right team takes it
    for seat in match.seats(LEFT):
        assert np.hypot(*(match.player(seat) - match.ball)) >= 9.15


def test_a_goal_scores_stops_play_and_the_other_side_kicks_off():
    match = Match(deterministic=True)
    in_play(match, (49.0, 0.0), {9: (48.5, 0.0, 0.0)})
    kick(match, 9, 100.0, 0.0)
    while match.mode == M.PLAY_ON and match.time < 20:
        run(match, 1)
    assert match.mode == M.AFTER_GOAL_L and match.score == [1, 0]
    assert "goal_l_1" in [message for _, message in match.messages]
    stopped_at = match.time
    run(match, 50)
    assert match.time == stopped_at and match.mode == M.AFTER_GOAL_L  # the clock stands for 50 cycles
    run(match, 1)
    assert match.mode == M.KICK_OFF_R and match.time == stopped_at + 1
    assert np.allclose(match.ball, (0.0, 0.0))
    for seat in match.seats(LEFT):  # the left team back in its half, out of the centre circle
        assert match.player(seat)[0] <= 0.0 and np.hypot(*match.player(seat)) >= 9.15


def test_behind_the_goal_line_a_goal_kick_or_a_corner_kick_by_who_touched_it_last():
    for kicker, expected in ((9, M.GOAL_KICK_R), (15, M.CORNER_KICK_L)):
        match = Match(deterministic=True)
        in_play(match, (50.0, 20.0), {kicker: (49.5, 20.0, 0.0)})
        kick(match, kicker, 100.0, 0.0)
        run(match, 3)
        assert match.mode == expected
        if expected == M.GOAL_KICK_R:
            assert np.allclose(match.ball, (47.0, 9.16))  # the goal area's corner on its side
        else:
            assert np.allclose(match.ball, (51.5, 33.0))  # the corner, a metre in


def test_a_player_beyond_the_second_last_defender_at_a_pass_is_offside_when_it_plays_the_ball():
    match = Match(deterministic=True)
    # the right team's goalie on its line and one defender at x = 20: the offside line
    in_play(
        match, (0.0, 0.0), {0: (-0.5, 0.0, 0.0), 10: (30.0, 0.0, 180.0), 11: (52.0, 0.0, 180.0), 12: (20.0, 5.0, 180.0)}
    )
    kick(match, 0, 100.0, 0.0)  # a pass to the left player standing at x = 30
    for _ in range(30):
        run(match, 1)
        if match.mode != M.PLAY_ON:
            break
    assert match.mode == M.OFFSIDE_L
    assert match.kick_off_side == RIGHT
    assert np.allclose(match.ball, (20.0, 0.0), atol=1e-6)  # on the offside line, at the player's y
    run(match, 31)
    assert match.mode == M.FREE_KICK_R


def test_a_goalie_catch_in_its_area_gives_it_the_ball_outside_a_catch_fault():
    match = Match(deterministic=True)
    in_play(match, (48.0, 0.0), {11: (48.8, 0.0, 180.0)})
    commands = noops(match)
    commands[11] = (ActionType.CATCH, 0.0, 0.0)
    match.step(commands)
    assert match.mode == M.FREE_KICK_R and match.ball_catcher == 11
    run(match, 3)
    assert np.hypot(*(match.ball - match.player(11))) == pytest.approx(0.385)  # held in front of it
    assert match.move(11, -40.0, 10.0)  # it may move with the ball, twice
    assert match.move(11, -41.0, 10.0)
    assert not match.move(11, -42.0, 10.0)

    match = Match(deterministic=True)
    in_play(match, (30.0, 0.0), {11: (30.8, 0.0, 180.0)})  # 22 m out: no hands there
    commands = noops(match)
    commands[11] = (ActionType.CATCH, 0.0, 0.0)
    match.step(commands)
    assert match.mode == M.CATCH_FAULT_R
    run(match, 31)
    assert match.mode == M.FREE_KICK_L


def test_a_goalie_may_not_catch_a_ball_its_teammate_kicked_to_it():
    match = Match(deterministic=True)
    in_play(match, (45.0, 0.0), {12: (44.5, 0.0, 0.0), 11: (50.0, 0.0, 180.0)})
    kick(match, 12, 30.0, 0.0)  # the right defender plays it back towards its own goalie
    for _ in range(20):
        if np.hypot(*(match.ball - match.player(11))) < 1.0:
            break
        run(match, 1)
    commands = noops(match)
    commands[11] = (ActionType.CATCH, 0.0, 0.0)
    match.step(commands)
    assert match.mode == M.BACK_PASS_R
    run(match, 31)
    assert match.mode == M.INDIRECT_FREE_KICK_L


def test_the_halves_switch_the_kick_off_and_the_match_ends_at_time():
    match = Match(rules=MatchRules(half_time=20, nr_extra_halfs=0, kick_off_wait=3), deterministic=True)
    run(match, 3)
    assert match.mode == M.KICK_OFF_L
    match.world.position[1 + 9] = (-0.5, 0.0)
    kick(match, 9, 20.0, 0.0)
    run(match, 40)
    assert (match.time, match.mode) == (20, M.BEFORE_KICK_OFF) or match.calls[-1].mode == M.KICK_OFF_R
    assert any(call.mode == M.KICK_OFF_R and call.time == 20 for call in match.calls)
    match.world.position[12] = (0.5, 0.0)
    match.world.body_angle[11] = 180.0
    kick(match, 11, 20.0, 0.0)
    run(match, 30)
    assert match.over and match.time == 40
    assert ("time_up" in [message for _, message in match.messages]) and match.calls[-1].mode == M.TIME_OVER


def test_a_ball_that_nobody_moves_is_dropped():
    match = Match(rules=MatchRules(drop_ball_time=20), deterministic=True)
    in_play(match, (10.0, 10.0), {})
    run(match, 20)
    assert match.mode == M.PLAY_ON
    run(match, 1)
    assert [call.mode for call in match.calls[-2:]] == [M.DROP_BALL, M.PLAY_ON]


def test_bad_rules_and_commands_are_refused_with_the_reason():
    with pytest.raises(ConfigError, match="half_time"):
        MatchRules(half_time=0)
    with pytest.raises(ConfigError, match="1 to 11"):
        Match(12, 11)
    match = Match(deterministic=True)
    assert not match.move(1, float("nan"), 0.0)
    commands = noops(match)
    commands[3] = (ActionType.KICK, float("nan"), 0.0)
    match.step(np.nan_to_num(commands))  # the match goes on
    assert match.mode == M.BEFORE_KICK_OFF
