"""Actuators and movement against rcssserver's equations, noise off."""

import math

import numpy as np
import pytest

from sim.actions import ActionType, server_commands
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


def test_a_fast_ball_passes_through_a_player_as_in_rcssserver():
    """rcssserver moves objects a whole cycle at a time and only then resolves overlaps: a ball at
    3 m/cycle that jumps over a player's 0.77 m never touches it (Stadium::collisions)."""
    params = ServerParams()
    world = world_with([(10.0, 0.0)], ball=(8.5, 0.0), ball_velocity=(params.ball_speed_max, 0.0))
    world.step(np.array([NOOP]), None)
    assert world.position[0, 0] == pytest.approx(11.5)
    assert world.collided_with_ball == [] and np.allclose(world.position[1], (10.0, 0.0))


def test_overlapping_ball_and_player_are_moved_apart_and_bounce_back():
    """Stadium::calcCollisionPos: both moved apart about their midpoint to just over the sum of the
    radii; MPObject::updateCollisionVel: each velocity times -0.1 (after the decay)."""
    params = ServerParams()
    world = world_with([(10.0, 0.0)], ball=(9.0, 0.0), ball_velocity=(0.9, 0.0))
    world.step(np.array([NOOP]), None)
    reach = params.ball_size + params.player_size
    # the ball moved to 9.9, 0.1 inside the player: the midpoint is 9.95
    assert world.position[0, 0] == pytest.approx(9.95 - reach / 2, abs=1e-9)
    assert world.position[1, 0] == pytest.approx(9.95 + reach / 2, abs=1e-9)
    assert world.velocity[0, 0] == pytest.approx(-0.1 * 0.9 * params.ball_decay)
    assert world.collided_with_ball == [0]


def test_players_running_into_each_other_are_separated_symmetrically():
    world = world_with([(0.0, 0.0), (1.0, 0.0)])
    world.velocity[1:] = [(0.5, 0.0), (-0.5, 0.0)]
    world.step(np.array([NOOP, NOOP]), None)
    assert world.position[1, 0] == pytest.approx(0.5 - 0.3, abs=1e-9)
    assert world.position[2, 0] == pytest.approx(0.5 + 0.3, abs=1e-9)
    assert world.velocity[1:, 0] == pytest.approx([-0.1 * 0.5 * 0.4, 0.1 * 0.5 * 0.4])


def test_the_posts_sit_outside_the_goal_mouth_and_reflect_the_ball():
    """nearestPost: (52.5 - 0.06, 7.01 + 0.06); a ball aimed at the post's centre comes straight back
    at the same speed (MPObject::_inc)."""
    world = world_with([(-40.0, 0.0)], ball=(50.0, 7.07), ball_velocity=(3.0, 0.0))
    world.step(np.array([NOOP]), None)
    # it hits the post's rim (radius 0.06 + 0.085) at x = 52.44 - 0.145 and the rest of the move
    # is reflected
    hit = 52.44 - 0.145
    assert world.position[0] == pytest.approx((hit - (50.0 + 3.0 - hit), 7.07), abs=1e-6)
    assert world.velocity[0] == pytest.approx((-3.0 * 0.94, 0.0), abs=1e-9)
    # just inside the mouth (y = 6.9) the ball crosses the line untouched
    world = world_with([(-40.0, 0.0)], ball=(50.0, 6.9), ball_velocity=(2.0, 0.0))
    world.step(np.array([NOOP]), None)
    assert world.position[0] == pytest.approx((52.0, 6.9))
    world.step(np.array([NOOP]), None)
    assert world.position[0, 0] > 52.5


def test_back_dash_rate_comes_from_the_unflipped_direction():
    """Player::dash: Dash(-100, 0) is rated at direction 0 (rate 1) and pushed backwards: 0.6."""
    world = world_with([(-40.0, 0.0)])
    world.step(np.array([[ActionType.DASH, -100, 0]]), None)
    assert world.position[1, 0] - (-40.0) == pytest.approx(-0.6, abs=1e-9)
    world = world_with([(-40.0, 0.0)])
    world.step(np.array([[ActionType.DASH, -100, 180]]), None)  # rated at 180 (0.6), pushed forwards
    assert world.position[1, 0] - (-40.0) == pytest.approx(0.36, abs=1e-9)


@pytest.mark.parametrize("asked, executed", [(30.0, 45.0), (20.0, 0.0), (-100.0, -90.0), (112.5, 90.0), (170.0, 180.0)])
def test_the_server_rounds_dash_directions_to_45_degrees(asked, executed):
    moved = []
    for direction in (asked, executed):
        world = world_with([(-40.0, 0.0)])
        world.step(np.array([[ActionType.DASH, 100, direction]]), None)
        moved.append(world.position[1].copy())
    assert moved[0] == pytest.approx(moved[1], abs=1e-12)


def test_extra_stamina_lets_an_exhausted_player_dash_a_little():
    params = ServerParams()
    world = world_with([(-40.0, 0.0)])
    world.stamina[:] = 0.0
    world.step(np.array([[ActionType.DASH, 100, 0]]), None)
    assert world.position[1, 0] - (-40.0) == pytest.approx(params.extra_stamina * params.dash_power_rate)
    # 0 left, then the cycle's recovery, at a recovery already lowered by the exhaustion
    assert world.stamina[0] == pytest.approx((1.0 - params.recover_dec) * params.stamina_inc_max)


def test_tackle_succeeds_in_front_and_ignores_the_next_nine_commands():
    params = ServerParams()
    world = world_with([(0.0, 0.0)], ball=(1.0, 0.0))
    world.step(np.array([[ActionType.TACKLE, 0, 0]]), None)
    # Player::tackle: max_tackle_power * tackle_power_rate straight ahead, ball dead ahead
    assert world.velocity[0, 0] == pytest.approx(100 * 0.027 * params.ball_decay)
    for _ in range(params.tackle_cycles - 1):
        world.step(np.array([[ActionType.DASH, 100, 0]]), None)
        assert np.allclose(world.velocity[1], 0.0)  # the dashes are ignored
    world.step(np.array([[ActionType.DASH, 100, 0]]), None)
    assert world.velocity[1, 0] > 0.0  # the tenth cycle's dash is executed


def test_tackle_power_falls_with_the_tackle_direction_and_the_ball_angle():
    params = ServerParams()
    world = world_with([(0.0, 0.0)], ball=(1.0, 0.0))
    world.step(np.array([[ActionType.TACKLE, 0, 90]]), None)
    # (max_back + (max - max_back) * (1 - 90 / 180)) * tackle_power_rate, back power 0
    assert world.velocity[0, 1] == pytest.approx(50 * 0.027 * params.ball_decay)
    world = world_with([(0.0, 0.0)], ball=(0.5, 0.5))
    world.step(np.array([[ActionType.TACKLE, 0, 0]]), None)
    assert math.hypot(*world.velocity[0]) == pytest.approx(100 * 0.027 * (1 - 0.5 * 45 / 180) * params.ball_decay)


def test_only_the_goalie_catches_inside_the_catchable_area():
    world = world_with([(0.0, 0.0), (20.0, 0.0)], ball=(0.9, 0.0), goalies=(False, True))
    world.step(np.array([[ActionType.CATCH, 0, 0], NOOP]), None)
    assert world.caught_by == -1 and not world.last_action_ok[0]
    keeper = world_with([(20.0, 0.0), (0.0, 0.0)], ball=(0.9, 0.0), goalies=(False, True))
    keeper.step(np.array([NOOP, [ActionType.CATCH, 0, 0]]), None)
    assert keeper.caught_by == 1


def test_a_catch_moves_the_goalie_to_the_ball_facing_it():
    """Player::goalieCatch: the goalie steps to touching distance of the ball, stops, faces it."""
    params = ServerParams()
    keeper = world_with([(20.0, 0.0), (0.0, 0.0)], ball=(0.6, 0.8), goalies=(False, True))
    keeper.step(np.array([NOOP, [ActionType.CATCH, 0, 53.13]]), None)
    assert keeper.caught_by == 1
    reach = params.ball_size + params.player_size
    assert keeper.position[2] == pytest.approx(np.array([0.6, 0.8]) * (1.0 - reach), abs=1e-6)
    assert keeper.body_angle[1] == pytest.approx(math.degrees(math.atan2(0.8, 0.6)))
    assert np.allclose(keeper.velocity[2], 0.0)


def test_every_catch_attempt_bans_catching_for_the_next_four_cycles():
    """Player::goalieCatch sets catch_ban_cycle (5) on every attempt, Player::updateCapacity counts
    it down at each cycle's end: attempts 1 to 4 cycles later are refused, the 5th is allowed."""
    keeper = world_with([(20.0, 0.0), (0.0, 0.0)], ball=(5.0, 0.0), goalies=(False, True))
    catch = np.array([NOOP, [ActionType.CATCH, 0, 0]])
    keeper.step(catch, None)  # out of reach: fails, and starts the ban
    for _ in range(4):
        keeper.position[0], keeper.velocity[0] = (0.9, 0.0), 0.0
        keeper.step(catch, None)
        assert keeper.caught_by == -1 and not keeper.last_action_ok[1]
    keeper.position[0], keeper.velocity[0] = (0.9, 0.0), 0.0
    keeper.step(catch, None)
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


def test_hfos_turn_is_an_angle_the_conversion_makes_the_moment():
    """sim.actions.server_commands (librcsc's setTurn): an HFO TURN by 30 degrees while moving is
    sent as the moment 30 * (1 + inertia_moment * speed), and the body turns by 30."""
    params = ServerParams()
    world = world_with([(-40.0, 0.0)])
    world.velocity[1] = (0.1, 0.0)
    command = server_commands(np.array([[ActionType.TURN, 0, 30]]), world)
    assert command[0, 2] == pytest.approx(30 * (1 + params.inertia_moment * 0.1))
    world.step(command, None)
    assert world.body_angle[0] == pytest.approx(30.0, abs=1e-3)


def test_hfos_catch_aims_at_the_ball_and_a_kick_out_of_reach_is_not_sent():
    keeper = world_with([(20.0, 0.0), (0.0, 0.0)], ball=(0.0, 1.0), goalies=(False, True))
    command = server_commands(np.array([[ActionType.KICK, 50, 0], [ActionType.CATCH, 0, -120]]), keeper)
    assert int(command[0, 0]) == ActionType.NOOP  # the offense player is 20 m from the ball
    assert command[1, 2] == pytest.approx(90 + math.degrees(math.atan2(0.5, 1.2)))
    keeper.step(command, None)
    assert keeper.caught_by == 1


def test_hfos_kick_power_is_never_negative():
    """librcsc's setKick bounds an HFO KICK's power to [0, max_power] and rounds it to 0.001: a
    kick at -60 through HFO's API leaves the ball where it was (the server alone would kick it
    backwards at 60), and 150 goes out as 100."""
    world = world_with([(0.0, 0.0)], ball=(0.7, 0.0))
    command = server_commands(np.array([[ActionType.KICK, -60.0, 0.0]]), world)
    assert command[0, 1] == 0.0
    world.step(command, None)
    assert np.allclose(world.velocity[0], 0.0, atol=1e-9)
    pair = world_with([(0.0, 0.0), (0.0, 0.2)], ball=(0.7, 0.0))
    command = server_commands(np.array([[ActionType.KICK, 150.0, 0.0], [ActionType.KICK, 33.33349, 0.0]]), pair)
    assert command[0, 1] == 100.0 and command[1, 1] == pytest.approx(33.333, abs=1e-9)
