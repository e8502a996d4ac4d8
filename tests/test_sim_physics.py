"""Actuators and movement against rcssserver's equations, noise off."""

import math

import numpy as np
import pytest

from sim.actions import ActionType
from sim.params import ServerParams
from sim.world import World

NOOP = [ActionType.NOOP, 0, 0]


def world_with(players, ball=(0.0, 30.0), angles=None, ball_velocity=(0.0, 0.0), params=None, goalies=None):
    params = params or ServerParams()
    world = World(params, len(players), goalies)
    world.set_state(
        np.array(ball, float),
        np.array(ball_velocity, float),
        np.array(players, float),
        angles if angles is not None else [0.0] * len(players),
    )
    return world


def test_full_power_dash_converges_to_one_metre_per_cycle():
    world = world_with([(-40.0, 0.0)])
    moved = []
    for _ in range(40):
        before = world.position[1, 0]
        world.step(np.array([[ActionType.DASH, 100, 0]]), None)
        moved.append(world.position[1, 0] - before)
    assert moved[0] == pytest.approx(0.6, abs=1e-6)  # first cycle: accel 100 * 0.006
    assert moved[-1] == pytest.approx(1.0, abs=0.01)  # steady state u = 0.4u + 0.6


@pytest.mark.parametrize("direction, rate", [(0, 1.0), (90, 0.4), (-90, 0.4), (180, 0.6), (45, 0.7), (135, 0.5)])
def test_dash_direction_rates(direction, rate):
    """rcssserver: 1 ahead, side_dash_rate 0.4 at 90 degrees, back_dash_rate 0.6 behind, linear between."""
    world = world_with([(-40.0, 0.0)])
    world.step(np.array([[ActionType.DASH, 100, direction]]), None)
    moved = world.position[1] - (-40.0, 0.0)
    assert np.hypot(*moved) == pytest.approx(100 * 0.006 * rate, abs=1e-9)
    heading = np.radians(direction)
    assert moved == pytest.approx(np.hypot(*moved) * np.array([np.cos(heading), np.sin(heading)]), abs=1e-9)


def test_dash_costs_stamina_and_backward_dash_costs_double():
    params = ServerParams()
    forward, backward = world_with([(-40.0, 0.0)]), world_with([(-40.0, 0.0)])
    forward.step(np.array([[ActionType.DASH, 100, 0]]), None)
    backward.step(np.array([[ActionType.DASH, -100, 0]]), None)
    recovered = params.stamina_inc_max  # recovery is 1 at full stamina
    assert forward.stamina[0] == pytest.approx(params.stamina_max - 100 + recovered)
    assert backward.stamina[0] == pytest.approx(params.stamina_max - 200 + recovered)


def test_turn_is_damped_by_speed():
    params = ServerParams()
    still = world_with([(-40.0, 0.0)])
    still.step(np.array([[ActionType.TURN, 0, 90]]), None)
    assert still.body_angle[0] == pytest.approx(90.0)
    moving = world_with([(-40.0, 0.0)])
    moving.step(np.array([[ActionType.DASH, 100, 0]]), None)
    speed = math.hypot(*moving.velocity[1])
    moving.step(np.array([[ActionType.TURN, 0, 90]]), None)
    assert moving.body_angle[0] == pytest.approx(90.0 / (1 + params.inertia_moment * speed))


@pytest.mark.parametrize("gap, ball_angle", [(0.1, 0.0), (0.5, 0.0), (0.3, 60.0), (0.65, -120.0)])
def test_kick_speed_matches_the_equation(gap, ball_angle):
    params = ServerParams()
    distance = params.player_size + params.ball_size + gap
    ball = (distance * math.cos(math.radians(ball_angle)), distance * math.sin(math.radians(ball_angle)))
    world = world_with([(0.0, 0.0)], ball=ball)
    world.step(np.array([[ActionType.KICK, 80, 0]]), None)
    # rcssserver's Player::kick (docs/REFERENCES.md):
    # power * kick_power_rate * (1 - 0.25 dir_diff / 180 - 0.25 gap / kickable_margin)
    expected = min(80 * 0.027 * (1 - 0.25 * abs(ball_angle) / 180 - 0.25 * gap / 0.7), params.ball_accel_max)
    # speed after one cycle is the kick's speed times the ball decay
    assert math.hypot(*world.velocity[0]) == pytest.approx(expected * params.ball_decay, rel=1e-6)
    assert world.last_action_ok[0]


def test_kick_out_of_reach_does_nothing_and_reports_failure():
    world = world_with([(0.0, 0.0)], ball=(1.5, 0.0))
    world.step(np.array([[ActionType.KICK, 100, 0]]), None)
    assert np.allclose(world.velocity[0], 0.0)
    assert not world.last_action_ok[0]


def test_perfect_kick_travels_about_fifty_metres():
    params = ServerParams()
    world = world_with([(-40.0, 0.0)], ball=(-40.0 + params.player_size + params.ball_size, 0.0))
    world.step(np.array([[ActionType.KICK, 100, 0]]), None)
    for _ in range(200):
        world.step(np.array([NOOP]), None)
    assert 40.0 < world.position[0, 0] + 40.0 < 50.0  # a 2.7 m/cycle kick: 2.7 / (1 - 0.94) = 45 m


def test_fast_ball_cannot_pass_through_a_player():
    params = ServerParams()
    world = world_with([(10.0, 0.0)], ball=(5.0, 0.0), ball_velocity=(params.ball_speed_max, 0.0))
    for _ in range(10):
        world.step(np.array([NOOP]), None)
        assert world.position[0, 0] < 10.0, "the ball tunnelled through the player"


def test_ball_bounces_off_a_post():
    world = world_with([(-40.0, 0.0)], ball=(48.0, 7.01), ball_velocity=(2.5, 0.0))
    for _ in range(5):
        world.step(np.array([NOOP]), None)
    assert world.position[0, 0] < 52.5  # bounced back from the post at (52.5, 7.01)


def test_tackle_succeeds_in_front_and_freezes():
    params = ServerParams()
    world = world_with([(0.0, 0.0)], ball=(1.0, 0.0))
    world.step(np.array([[ActionType.TACKLE, 0, 0]]), None)
    assert world.velocity[0, 0] > 0.5
    assert world.frozen[0] == params.tackle_cycles
    world.step(np.array([[ActionType.DASH, 100, 0]]), None)
    assert np.allclose(world.velocity[1], 0.0)  # frozen players do not move


def test_only_the_goalie_catches_inside_the_catchable_area():
    world = world_with([(0.0, 0.0), (20.0, 0.0)], ball=(0.9, 0.0), goalies=(False, True))
    world.step(np.array([[ActionType.CATCH, 0, 0], NOOP]), None)
    assert world.caught_by == -1 and not world.last_action_ok[0]
    keeper = world_with([(20.0, 0.0), (0.0, 0.0)], ball=(0.9, 0.0), goalies=(False, True))
    keeper.step(np.array([NOOP, [ActionType.CATCH, 0, 0]]), None)
    assert keeper.caught_by == 1


def test_noise_is_seeded_and_off_in_deterministic_mode():
    def run(seed):
        world = world_with([(0.0, 0.0)], ball=(0.5, 0.0))
        rng = np.random.default_rng(seed) if seed is not None else None
        world.step(np.array([[ActionType.KICK, 100, 0]]), rng)
        for _ in range(5):
            world.step(np.array([[ActionType.DASH, 100, 30]]), rng)
        return world.position.copy()

    assert np.array_equal(run(1), run(1))
    assert not np.array_equal(run(1), run(2))
    assert np.array_equal(run(None), run(None))
    assert not np.array_equal(run(None), run(1))
