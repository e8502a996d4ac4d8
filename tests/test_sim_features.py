"""The HFO feature vectors for known states, the view cone, quantisation and symmetry."""

import math

import numpy as np
import pytest
from scenarios import place, scenario

from sim import features as F
from sim.hfo import HFOConfig, HFOGame
from sim.perception import quantize_distance


def observe(game):
    game.perception.reset()
    game.perception.update(game.world)
    return game.observations()


def test_layout_sizes():
    assert F.low_level_size(0, 0) == 59
    assert F.low_level_size(0, 1) == 68
    assert F.high_level_size(0, 0) == 12
    layout = F.LowLevelLayout(1, 2)
    assert layout.size == 58 + 9 + 18 + 1 and len(layout.names()) == layout.size
    assert layout.opponent(0) == 66 and layout.teammate_unum(0) == 82 and layout.opponent_unum(1) == 84


def test_known_state_landmarks_and_self():
    game = scenario()
    place(game, ball=(41.0, 0.0), players=[(40.0, 0.0)], angles=[0.0])
    o = observe(game)[0]
    assert o[F.SELF_POSITION_VALID] == 1 and o[F.SELF_BODY_COS] == pytest.approx(1.0)
    assert o[F.GOAL_CENTRE] == pytest.approx(0.0, abs=1e-12) and o[F.GOAL_CENTRE + 1] == pytest.approx(1.0)
    assert o[F.GOAL_CENTRE + 2] == pytest.approx(2 * (1 - 12.5 / F.MAX_DISTANCE) - 1)
    top = math.atan2(-7.01, 12.5)
    assert (o[F.GOAL_POST_TOP], o[F.GOAL_POST_TOP + 1]) == pytest.approx((math.sin(top), math.cos(top)))
    assert o[F.KICKABLE] == 1.0  # gap 1.0 - 0.385 < 0.7
    assert o[F.BALL_POSITION_VALID] == 1 and o[F.BALL_ANGLE_COS] == pytest.approx(1.0)
    assert o[F.BALL_PROXIMITY] == pytest.approx(2 * (1 - 1.0 / F.MAX_DISTANCE) - 1)
    assert o[46] == pytest.approx(2 * (1 - 40 / 57.75) - 1) and o[47] == pytest.approx(2 * (1 - 12.5 / 57.75) - 1)
    assert o[F.STAMINA] == 1.0 and o[F.FROZEN] == -1.0 and o[-1] == 1.0


def test_angles_are_relative_to_the_body():
    game = scenario()
    place(game, ball=(30.0, 10.0), players=[(30.0, 0.0)], angles=[90.0])  # facing +y, ball straight ahead
    o = observe(game)[0]
    assert (o[F.BALL_ANGLE_SIN], o[F.BALL_ANGLE_COS]) == pytest.approx((0.0, 1.0), abs=1e-9)
    assert (o[F.SELF_BODY_SIN], o[F.SELF_BODY_COS]) == pytest.approx((1.0, 0.0), abs=1e-9)


def test_opponents_sorted_by_distance_with_unums():
    game = scenario(defense=2)
    place(game, ball=(20.0, 0.0), players=[(20.0, 5.0), (50.0, 0.0), (25.0, 5.0)])
    o = observe(game)[0]
    layout = F.LowLevelLayout(0, 2)
    near, far = layout.opponent(0), layout.opponent(1)
    assert o[near + 2] > o[far + 2]  # proximity of the closest first
    assert o[layout.opponent_unum(0)] == pytest.approx(0.02) and o[layout.opponent_unum(1)] == pytest.approx(0.01)


def test_unseen_ball_behind_is_invalid_but_near_ball_is_felt():
    game = HFOGame(HFOConfig(offense=1, defense=0, deterministic=True))
    game.reset(0)
    place(game, ball=(20.0, 0.0), players=[(30.0, 0.0)], angles=[0.0])  # ball 10 m behind
    o = observe(game)[0]
    assert o[F.BALL_POSITION_VALID] == -1 and o[F.BALL_PROXIMITY] == 0.0
    place(game, ball=(28.0, 0.0), players=[(30.0, 0.0)], angles=[0.0])  # 2 m behind: within 3 m
    assert observe(game)[0][F.BALL_POSITION_VALID] == 1


def test_memory_keeps_the_ball_valid_for_librcscs_windows():
    """librcsc's counts: the ball's relative position is valid for 5 cycles after its last sight,
    its velocity for 10 (HFO's rposValid, velValid)."""
    from sim.perception import BALL_RPOS_VALID, BALL_VEL_VALID

    game = HFOGame(HFOConfig(offense=1, defense=0, deterministic=True))
    game.reset(0)
    place(game, ball=(40.0, 0.0), players=[(30.0, 0.0)], angles=[0.0], ball_velocity=(0.5, 0.0))
    observe(game)
    game.world.body_angle[0] = 180.0  # turn away: no turn of the neck brings the ball into view
    for cycle in range(1, BALL_VEL_VALID + 1):
        game.perception.update(game.world)
        o = game.observations()[0]
        assert o[F.BALL_POSITION_VALID] == (1 if cycle < BALL_RPOS_VALID else -1), cycle
        assert o[F.BALL_VELOCITY_VALID] == (1 if cycle < BALL_VEL_VALID else -1), cycle


def test_distances_are_quantised_as_rcssserver_does():
    game = HFOGame(HFOConfig(offense=1, defense=0, deterministic=True))
    game.reset(0)
    place(game, ball=(47.3, 0.0), players=[(30.0, 0.0)], angles=[0.0])
    observe(game)
    seen = game.perception.percept(game.world, 0)[0]
    assert seen["object"] == "ball"
    assert seen["distance"] == pytest.approx(float(quantize_distance(np.array(17.3), 0.1)))
    assert seen["distance"] != pytest.approx(17.3, abs=1e-3) and abs(seen["distance"] - 17.3) < 0.06 * 17.3
    # remembered where librcsc puts it: at the middle of the distances the server shows as 17.3 (its
    # ObjectTable), from where the player believes it stands (its localisation)
    remembered = game.perception.memory_position[0, 0] - game.perception.estimate[0, 0:2]
    distances = np.linspace(15.0, 20.0, 500_001)
    shown_alike = distances[np.isclose(quantize_distance(distances, 0.1), seen["distance"])]
    assert np.hypot(*remembered) == pytest.approx((shown_alike.min() + shown_alike.max()) / 2, abs=1e-4)


def test_percept_reports_distance_and_direction_changes():
    game = scenario(defense=1)
    place(game, ball=(35.0, 0.0), players=[(30.0, 0.0), (40.0, 0.0)], ball_velocity=(1.0, 0.0))
    game.perception.update(game.world)
    ball = game.perception.percept(game.world, 0)[0]
    assert ball["distance_change"] == pytest.approx(1.0) and ball["direction_change"] == pytest.approx(0.0)
    keeper = game.perception.percept(game.world, 0)[1]
    assert keeper["object"] == ("defense", 1) and keeper["body_direction"] == pytest.approx(0.0)


@pytest.mark.parametrize("fullstate", [True, False])
def test_mirrored_situation_gives_the_same_observation_to_either_side(fullstate):
    def observations(offense_pos, offense_angle, defense_pos, defense_angle, ball, ball_velocity):
        game = HFOGame(HFOConfig(offense=1, defense=1, deterministic=True, fullstate=fullstate))
        game.reset(0)
        place(
            game,
            ball=ball,
            players=[offense_pos, defense_pos],
            angles=[offense_angle, defense_angle],
            ball_velocity=ball_velocity,
        )
        return observe(game)

    a = observations((30.0, 5.0), 20.0, (45.0, -3.0), 170.0, (33.0, 2.0), (0.3, -0.2))
    # the same situation from the other team's side: positions rotated by 180 degrees, roles swapped
    b = observations((-45.0, 3.0), -10.0, (-30.0, -5.0), 200.0, (-33.0, -2.0), (-0.3, 0.2))
    # everything but the opponent's uniform number, which is HFO's: the offense wears 11, the goalie 1
    unum = F.LowLevelLayout(teammates=0, opponents=1).opponent_unum(0)
    same = np.arange(len(a[0])) != unum
    np.testing.assert_allclose(a[0][same], b[1][same], atol=1e-9)
    np.testing.assert_allclose(a[1][same], b[0][same], atol=1e-9)
    # (each sees the other only where it stands at x > 0 in its own frame)
    assert (a[0][unum], a[1][unum], b[0][unum], b[1][unum]) == pytest.approx((0.01, -1.0, -1.0, 0.11))


def test_high_level_features():
    game = scenario(defense=1, features="high")
    place(game, ball=(40.5, 0.0), players=[(40.0, 0.0), (52.0, 0.0)])
    o = game.observations()[0]
    assert o.shape == (10 + 3 + 2,)
    assert o[0] == pytest.approx(F.normalize(40.0, 0, 52.5)) and o[5] == 1.0  # x, able to kick
    assert 0.0 < o[8] < 1.0  # some of the goal is open past the goalie
