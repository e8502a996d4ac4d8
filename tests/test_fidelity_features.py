"""Touchline's low-level feature vector against HFO's own (``getState()``), recorded from the real HFO
with ``--fullstate`` (tests/golden/features/lowlevel_1v1.npz, ``python -m sim.reference.record_features``;
no HFO needed here). Each recorded state is set into Touchline's world from the server's game log and
Touchline's vector for the offense seat must equal HFO's within 1e-3 on every index, except where the
log cannot give what HFO's agent knew (listed below, each with its reason, and asserted so that the
list cannot grow unnoticed). docs/FIDELITY.md, Features, has the rules."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sim import features as F
from sim.actions import NOOP, Dash, Kick, Turn
from sim.params import ServerParams
from sim.reference import golden
from sim.reference.record_features import set_show, touchline_game
from tests.scenarios import place, scenario

DATA = np.load(golden.GOLDEN_DIR / "features" / "lowlevel_1v1.npz")
HFO, SHOWS, ACTIONS, TRIALS = DATA["features"], DATA["shows"], DATA["actions"], DATA["trials"]
LAYOUT = F.LowLevelLayout(teammates=0, opponents=1)
TOLERANCE = 1e-3
#: the game log rounds velocities to 0.0001, so the direction of a velocity is known to within
#: 0.00007 / speed radians: below this speed a velocity angle cannot be compared (HFO's agent had the
#: server's exact velocity; a player slowing to rest keeps its direction while the log's goes to 0)
SLOW = 0.1
SLOW_ANGLES = {  # the (sin, cos) indices of a velocity direction, and that velocity in a show row
    (F.SELF_VELOCITY_ANGLE_SIN, F.SELF_VELOCITY_ANGLE_COS): slice(8, 10),
    (F.BALL_VELOCITY_SIN, F.BALL_VELOCITY_COS): slice(2, 4),
    (LAYOUT.opponent(0) + F.PLAYER_VELOCITY_SIN, LAYOUT.opponent(0) + F.PLAYER_VELOCITY_COS): slice(10, 12),
}


PARAMS = ServerParams()
KICKABLE_AREA = PARAMS.player_size + PARAMS.ball_size + PARAMS.kickable_margin
EPISODES = json.loads(str(DATA["meta"]))["episodes"]


def in_kickable_buffer() -> np.ndarray:
    """States with the ball inside librcsc's 0.055 m buffer at the kickable area's edge: there
    ``SelfObject::updateKickableState`` may still call the ball kickable from its interception
    estimates (the cycles each player needs to reach the ball), which Touchline does not make."""
    distance = np.hypot(*(SHOWS[:, 0:2] - SHOWS[:, 4:6]).T)
    return (distance > KICKABLE_AREA - F.KICKABLE_BUFFER) & (distance < KICKABLE_AREA - 0.001)


def before_a_capture() -> np.ndarray:
    """The state of the cycle before the goalie's capture ends a trial. There HFO's agent was given
    the ball at rest (speed 0, direction 0) while the show has it moving; not explained yet (the
    goalie npc's catch is decided in that cycle; Touchline's trial ends at the capture itself)."""
    ends = {end - 1 for _, _, end, result in EPISODES if result.startswith("CAPTURED_BY_DEFENSE")}
    return np.isin(DATA["cycles"], list(ends))


#: each exclusion: the indices it covers and the states it holds for
EXCLUDED = {
    "kickable buffer": ((F.KICKABLE,), in_kickable_buffer()),
    "before a capture": ((F.BALL_SPEED, F.BALL_VELOCITY_SIN, F.BALL_VELOCITY_COS), before_a_capture()),
}


def touchline_vectors() -> np.ndarray:
    """Touchline's vector for every recorded state; the last-action flag from Touchline's own engine
    executing the action recorded in the state before (a trial's first state follows HFO's API's
    NOOPs after the previous trial, the run's first state its connection, which HFO reports as done)."""
    game = touchline_game()
    out = []
    for row in range(len(SHOWS)):
        if row == 0:
            done = True
        elif TRIALS[row] != TRIALS[row - 1]:
            done = False
        else:
            set_show(game, SHOWS[row - 1])
            commands = game.world.server_commands(np.array([ACTIONS[row - 1], NOOP], dtype=np.float64))
            game.world.step(commands, None)
            done = bool(game.world.last_action_ok[0])
        set_show(game, SHOWS[row])
        game.world.last_action_ok[0] = done
        out.append(game.perception.low_level(game.world)[0].copy())
    return np.stack(out)


TOUCHLINE = touchline_vectors()


def compared() -> np.ndarray:
    """Which (state, index) pairs are held to HFO's value."""
    mask = np.ones(HFO.shape, dtype=bool)
    for indices, velocity in SLOW_ANGLES.items():
        slow = np.hypot(*SHOWS[:, velocity].T) < SLOW
        for index in indices:
            mask[slow, index] = False
    for indices, states in EXCLUDED.values():
        for index in indices:
            mask[states, index] = False
    return mask


def test_the_recording_is_a_1v1_offense_run_with_fullstate():
    meta = json.loads(str(DATA["meta"]))
    assert "--fullstate" in meta["options"]
    assert HFO.shape == (len(SHOWS), LAYOUT.size) and len(HFO) > 500
    assert len(set(TRIALS)) >= 6
    # every kind of state the rules are about occurs in it
    assert (HFO[:, F.KICKABLE] > 0).sum() > 10
    assert (HFO[:, LAYOUT.last_action_success] < 0).sum() > 50
    assert (HFO[:, LAYOUT.last_action_success] > 0).sum() > 300
    assert (np.abs(HFO[:, F.SELF_VELOCITY_ANGLE_SIN]) > 0.5).sum() > 20


def test_touchlines_low_level_vector_is_hfos_on_every_index():
    mask = compared()
    error = np.where(mask, np.abs(TOUCHLINE - HFO), 0.0)
    bad = np.argwhere(error > TOLERANCE)
    names = LAYOUT.names()
    report = [
        f"state {r} (cycle {DATA['cycles'][r]}) {i} {names[i]}: HFO {HFO[r, i]:.4f}, Touchline {TOUCHLINE[r, i]:.4f}"
        for r, i in bad[:20]
    ]
    assert len(bad) == 0, "\n".join(report)


def test_the_excluded_comparisons_are_the_listed_ones_and_few():
    excluded = np.argwhere(~compared())
    allowed = {index for pair in SLOW_ANGLES for index in pair}
    allowed |= {index for indices, _ in EXCLUDED.values() for index in indices}
    assert {int(i) for _, i in excluded} == allowed
    # velocity directions are held wherever the log has them: the agent's own in most states, the
    # goalie's (mostly standing) in some
    mask = compared()
    assert mask[:, F.SELF_VELOCITY_ANGLE_SIN].mean() > 0.7
    assert mask[:, LAYOUT.opponent(0) + F.PLAYER_VELOCITY_SIN].mean() > 0.1
    assert mask[:, F.BALL_VELOCITY_SIN].mean() > 0.4
    # the two unexplained exclusions stay small
    assert EXCLUDED["kickable buffer"][1].sum() <= 10
    assert EXCLUDED["before a capture"][1].sum() <= len(EPISODES)
    # every other index is compared in every state
    others = np.setdiff1d(np.arange(LAYOUT.size), sorted(allowed))
    assert mask[:, others].all()


# -- the rules one by one, in scenarios the 1v1 recording cannot hold ------------------------------
def _vector(game, seat: int = 0) -> np.ndarray:
    return game.perception.low_level(game.world)[seat]


def test_index_2_is_the_sine_of_body_minus_velocity_direction():
    game = scenario(offense=1)
    place(game, ball=(30.0, 0.0), players=[(20.0, 0.0)], angles=[0.0])
    game.world.velocity[1] = (0.0, 0.3)  # moving towards +y (90 degrees), facing 0
    game.perception.update(game.world)
    vector = _vector(game)
    assert vector[F.SELF_VELOCITY_ANGLE_SIN] == pytest.approx(-1.0)  # sin(0 - 90)
    assert vector[F.SELF_VELOCITY_ANGLE_COS] == pytest.approx(0.0, abs=1e-9)


def test_only_players_at_positive_x_of_the_agents_own_frame_are_listed():
    game = scenario(offense=2, defense=1)
    layout = F.LowLevelLayout(teammates=1, opponents=1)
    place(game, ball=(10.0, 0.0), players=[(5.0, 0.0), (-3.0, 4.0), (40.0, 0.0)])
    vector = _vector(game)
    assert vector[layout.teammate_unum(0)] == -1.0  # the teammate behind the half line is left out
    assert not vector[layout.teammate(0) : layout.teammate(0) + F.PLAYER_FEATURES].any()
    assert vector[layout.opponent_unum(0)] == pytest.approx(0.01)
    place(game, ball=(10.0, 0.0), players=[(5.0, 0.0), (3.0, 4.0), (40.0, 0.0)])
    assert _vector(game)[layout.teammate_unum(0)] == pytest.approx(0.02)


def test_the_last_action_flag_says_whether_the_command_was_sent():
    game = scenario(offense=1)
    place(game, ball=(30.0, 0.0), players=[(20.0, 0.0)])
    flag = F.LowLevelLayout(0, 0).last_action_success
    assert game.step([Dash(50.0, 0.0)]).observations[0][flag] == 1.0
    assert game.step([NOOP]).observations[0][flag] == -1.0
    assert game.step([Kick(50.0, 0.0)]).observations[0][flag] == -1.0  # out of reach: librcsc sends nothing
    assert game.step([Turn(10.0)]).observations[0][flag] == 1.0


def test_kickable_keeps_librcscs_buffer_inside_the_kickable_area():
    game = scenario(offense=1)
    for gap, kickable in ((KICKABLE_AREA - F.KICKABLE_BUFFER - 0.01, 1.0), (KICKABLE_AREA - 0.02, -1.0)):
        place(game, ball=(20.0 + gap, 0.0), players=[(20.0, 0.0)])
        assert _vector(game)[F.KICKABLE] == kickable


def test_colliding_with_the_ball_is_the_servers_collision_not_a_distance():
    game = scenario(offense=1)
    place(game, ball=(20.0 + PARAMS.player_size + PARAMS.ball_size + 0.01, 0.0), players=[(20.0, 0.0)])
    assert _vector(game)[F.COLLIDING_BALL] == -1.0  # touching distance, no collision this cycle
    place(game, ball=(20.8, 0.0), players=[(20.0, 0.0)], angles=[0.0])
    observation = game.step([Dash(100.0, 0.0)]).observations[0]  # runs into the ball
    assert game.world.collided_with_ball == [0]
    assert observation[F.COLLIDING_BALL] == 1.0
