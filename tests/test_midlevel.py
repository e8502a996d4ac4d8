"""HFO's mid-level actions (KICK_TO, MOVE_TO, DRIBBLE_TO, INTERCEPT) and librcsc's Body_SmartKick
(sim.smart_kick), which every kick of SHOOT, PASS and KICK_TO plays: each does what HFO's does from
set positions, in-process and in the envs, and bad actions are refused by name."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scenarios import place, scenario

import teachers  # noqa: F401  (registers touchline/HFOMid-v0)
from sim import hfo_v0
from sim.actions import ActionType
from sim.hfo import Outcome
from sim.highlevel import (
    INTERCEPT,
    SHOOT,
    Controller,
    MidLevelType,
    as_mid_level,
    dribble_to,
    kick_to,
    mid_level_point,
    move_to,
)
from sim.smart_kick import Kicker, Situation


def _normalised(x: float, y: float, team: str = "offense") -> tuple[float, float]:
    """The inverse of ``mid_level_point``: HFO's normalised parameters of a team-frame point."""
    low, high = (-5.25, 57.75) if team == "offense" else (-57.75, 5.25)
    return 2.0 * (x - low) / (high - low) - 1.0, y / 37.4


def _run(game, action, cycles, seat=0, stop=None):
    """Play ``action`` for the seat (NOOP for the others) until ``stop(game)`` or ``cycles``; returns
    the commands played and the final status."""
    controller = Controller(game.specs[seat])
    commands, status = [], Outcome.IN_GAME
    for _ in range(cycles):
        if stop is not None and stop(game):
            break
        observation = game.perception.low_level(game.world)[seat]
        command = controller.command(action, observation)
        commands.append(command)
        actions = [command if k == seat else (ActionType.NOOP, 0.0, 0.0) for k in range(len(game.specs))]
        status = game.step(actions).status
        if status != Outcome.IN_GAME:
            break
    return commands, status


def test_the_normalised_target_is_hfos_absolute_position():
    assert np.allclose(mid_level_point(-1.0, -1.0, "offense"), (-5.25, -37.4))
    assert np.allclose(mid_level_point(1.0, 1.0, "offense"), (57.75, 37.4))
    assert np.allclose(mid_level_point(1.0, 0.0, "defense"), (5.25, 0.0))
    assert np.allclose(mid_level_point(*_normalised(30.0, -10.0), "offense"), (30.0, -10.0))


def test_move_to_reaches_its_point_and_stays():
    game = scenario(1, 0)
    place(game, ball=(0.0, 20.0), players=[(10.0, 0.0)], angles=[90.0])
    goal = np.array([25.0, -8.0])
    commands, _ = _run(game, move_to(*_normalised(*goal)), 60)
    assert np.hypot(*(game.world.position[1] - goal)) < 0.5
    assert commands[-1].type == ActionType.NOOP  # Body_GoToPoint within 0.25 m: nothing to do


def test_kick_to_sends_the_ball_near_its_target_at_the_given_speed():
    for speed, target, body in ((2.0, (30.0, 10.0), 0.0), (2.5, (20.0, 0.0), 0.0), (1.2, (10.0, -8.0), 90.0)):
        game = scenario(1, 0)
        place(game, ball=(10.5, 0.0), players=[(10.0, 0.0)], angles=[body])
        commands, _ = _run(game, kick_to(*_normalised(*target), speed), 4, stop=lambda g: not g.world.kickable()[0])
        kicks = [c for c in commands if c.type == ActionType.KICK]
        assert 1 <= len(kicks) <= 3 and len(kicks) == len(commands)  # a smart kick: up to three kicks
        ball = game.world.position[0]
        velocity = game.world.velocity[0] / game.world.params.ball_decay  # the speed the last kick gave
        heading = np.array(target) - ball
        assert math.hypot(*velocity) == pytest.approx(speed, abs=0.1)
        cosine = heading @ velocity / (np.hypot(*heading) * np.hypot(*velocity))
        assert cosine > math.cos(math.radians(3.0))  # towards the target


def test_kick_to_needs_the_ball():
    game = scenario(1, 0)
    place(game, ball=(20.0, 0.0), players=[(10.0, 0.0)])
    commands, _ = _run(game, kick_to(0.0, 0.0, 2.0), 1)
    assert commands[0].type == ActionType.NOOP


def test_intercept_gets_a_rolling_ball_and_then_faces_the_goal():
    game = scenario(1, 0)
    place(game, ball=(20.0, 10.0), players=[(15.0, 0.0)], ball_velocity=(0.0, -1.0))
    _run(game, INTERCEPT, 25, stop=lambda g: g.world.kickable()[0])
    assert game.world.kickable()[0]
    commands, _ = _run(game, INTERCEPT, 1)
    assert commands[0].type == ActionType.TURN  # reach cycle 0: Body_TurnToPoint, the ball untouched


def test_dribble_to_carries_the_ball_to_its_point():
    game = scenario(1, 0)
    place(game, ball=(0.5, 0.0), players=[(0.0, 0.0)], angles=[0.0])
    goal = np.array([15.0, 10.0])
    gaps = []
    for _ in range(80):
        _run(game, dribble_to(*_normalised(*goal)), 1)
        gaps.append(np.hypot(*(game.world.position[0] - game.world.position[1])))
    assert np.hypot(*(game.world.position[0] - goal)) < 2.5  # held within a couple of metres of the point
    assert max(gaps) < 4.0  # never kicked away


def test_smart_kick_moves_the_ball_round_the_body_when_one_kick_is_too_slow():
    # the ball behind the player: one kick from there gives it at most 1.87 m/cycle, so the first
    # kick of the sequence moves it to a place by the body with a better kick rate (it stays
    # kickable), and the last sends it at 2.7 m/cycle to the target
    game = scenario(1, 0)
    place(game, ball=(29.45, 0.0), players=[(30.0, 0.0)], angles=[0.0])
    target = (50.0, 0.0)
    commands, _ = _run(game, kick_to(*_normalised(*target), 2.7), 4, stop=lambda g: not g.world.kickable()[0])
    assert [c.type for c in commands] in ([ActionType.KICK] * 2, [ActionType.KICK] * 3)
    velocity = game.world.velocity[0] / game.world.params.ball_decay  # the speed the last kick gave
    assert math.hypot(*velocity) == pytest.approx(2.7, abs=0.05)
    assert abs(math.degrees(math.atan2(velocity[1], velocity[0]))) < 3.0


def test_shoot_takes_more_than_one_kick_when_one_is_too_slow():
    # a goalie off its line: the slowest course it cannot take is faster than one kick gives from
    # behind the body, so SHOOT's first kick moves the ball round the body
    game = scenario(1, 1)
    place(game, ball=(35.45, 3.0), players=[(36.0, 3.0), (47.0, 0.0)], angles=[0.0, 180.0])
    commands, status = _run(game, SHOOT, 30)
    kicks = [c for c in commands if c.type == ActionType.KICK]
    assert len(kicks) >= 2 and commands[1].type == ActionType.KICK


def test_smart_kick_holds_the_ball_when_no_sequence_gets_the_speed():
    kicker = Kicker()
    ball = np.array([30.6, 0.0])
    situation = Situation(np.array([30.0, 0.0]), np.zeros(2), 0.0, ball, np.zeros(2), True, [])
    sequence, command = kicker.smart_kick(situation, (52.5, 0.0), 2.5, 2.5 * 0.99)
    assert sequence is not None and command.type == ActionType.KICK
    # the wanted speed is out of reach of any sequence (at most ball_speed_max, 3 m/cycle): hold
    # the ball (keepReverse: pulled to the far side of the body), no shot
    sequence, command = kicker.smart_kick(situation, (52.5, 0.0), 3.0, 3.0 * 0.99, max_step=1)
    assert sequence is None and command.type == ActionType.KICK
    assert abs(command.direction) > 90.0  # backwards, away from the target


def test_bad_mid_level_actions_are_refused_by_name():
    for action, message in (
        ((3, 0.0, 0.0), "mid-level actions are KICK_TO 4"),
        ((MidLevelType.KICK_TO, 0.5, 0.5), r"KICK_TO takes \(x, y, speed\)"),
        ((MidLevelType.MOVE_TO, math.nan, 0.0), "finite"),
        ("kick", r"\(type, x, y, speed\)"),
    ):
        with pytest.raises(ValueError, match=message):
            as_mid_level(action)
    assert as_mid_level((MidLevelType.KICK_TO, 2.0, -3.0, 9.0)) == kick_to(1.0, -1.0, 3.0)  # clipped


def test_the_mid_level_envs_play_the_set():
    env = gym.make("touchline/HFOMid-v0")
    assert env.action_space == gym.spaces.Tuple(
        (gym.spaces.Discrete(4), gym.spaces.Box(np.array([-1, -1, 0], np.float32), np.array([1, 1, 3], np.float32)))
    )
    observation, _ = env.reset(seed=3)
    for _ in range(200):
        kickable = observation[12] > 0
        action = (0, np.array([*_normalised(52.5, 0.0), 3.0], np.float32)) if kickable else (3, np.zeros(3))
        observation, _, terminated, truncated, info = env.step(action)
        assert info["invalid_action"] is None
        if terminated or truncated:
            break
    assert terminated or truncated
    parallel = hfo_v0.parallel_env(offense_agents=1, defense_agents=1, action_set="mid")
    parallel.reset(seed=0)
    _, _, _, _, infos = parallel.step({"offense_1": (7, np.zeros(3)), "defense_1": (1, np.zeros(3))})
    assert "a mid action is (type 0..3" in infos["offense_1"]["invalid_action"]
    assert infos["defense_1"]["invalid_action"] is None
