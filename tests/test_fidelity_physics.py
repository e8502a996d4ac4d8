"""Touchline's engine against the real rcssserver: the golden traces (tests/golden, recorded from HFO
with noise off), cycle by cycle, and the noise rules by their distributions (docs/FIDELITY.md)."""

import math

import numpy as np
import pytest
from scipy import stats

from sim.actions import ActionType, server_commands
from sim.params import ServerParams
from sim.reference import compare, golden
from sim.world import World

TRACES = sorted(path for path in golden.GOLDEN_DIR.glob("*.npz") if not path.name.startswith("placements_"))
#: the log rounds positions and velocities to 0.0001: a bounce off a post (a 0.145 m circle)
#: magnifies that rounding of the first state, so over the 40 cycles after it a rollout drifts by
#: up to 0.0013 m while every single step stays within 0.001 (docs/FIDELITY.md)
ROLLOUT_TOLERANCE = {"post_2": 2e-3, "post_3": 2e-3}
TOLERANCE = 1e-3
BODY_TOLERANCE = 0.05  # degrees; the log has 0.001 and the trace's velocities 0.0001


@pytest.fixture(scope="module", params=TRACES, ids=lambda path: path.stem)
def summary(request):
    trace = golden.load(request.param)
    return trace, compare.compare_trace(trace, ServerParams(), TOLERANCE)


def test_every_cycle_from_the_servers_state_matches(summary):
    """Each cycle's rules alone: Touchline's World set to the server's state and given the server's
    commands reaches the server's next state."""
    trace, result = summary
    step = result["step"]
    assert step["steps_within_tolerance"] == trace.steps, f"first step over tolerance at {step}"
    assert step["body"]["max"] <= BODY_TOLERANCE


def test_a_whole_trace_from_its_first_state_matches(summary):
    """A rollout: errors of every rule accumulate as in a trial."""
    trace, result = summary
    tolerance = ROLLOUT_TOLERANCE.get(trace.name, TOLERANCE)
    rollout = result["rollout"]
    assert rollout["position"]["max"] <= tolerance, rollout["position"]
    assert rollout["velocity"]["max"] <= tolerance, rollout["velocity"]
    assert rollout["body"]["max"] <= BODY_TOLERANCE, rollout["body"]


def test_stamina_follows_the_server_to_exhaustion_and_back():
    trace = golden.load(golden.GOLDEN_DIR / "stamina.npz")
    result = compare.compare_trace(trace)
    assert result["rollout"]["stamina"]["max"] < 0.01


def _tackle_freezes(trace: golden.Trace, params: ServerParams) -> np.ndarray:
    """Per cycle and player: whether the player is inside a tackle's freeze."""
    frozen = np.zeros(trace.commands.shape[:2], dtype=bool)
    for k, i in zip(*np.nonzero(trace.commands[:, :, 0] == ActionType.TACKLE), strict=True):
        frozen[k + 1 : k + params.tackle_cycles, i] = True
    return frozen


@pytest.mark.parametrize("path", TRACES, ids=lambda path: path.stem)
def test_hfo_actions_become_the_commands_hfos_api_sent(path):
    """sim.actions.server_commands against librcsc: what each agent seat asked HFO's API for, turned
    into a server command in the server's state of that cycle, is the command the server received
    (TURN scaled by the speed, DASH directions rounded and powers conserved, CATCH aimed at the
    ball, KICK dropped when the ball is out of reach). Tolerance 0.05: the trace's velocities are
    rounded to 0.0001, and a TURN's moment and a conserved DASH's power are scaled by them."""
    trace = golden.load(path)
    if trace.name == "tackle_1":
        pytest.skip("the first trial's first commands land a cycle off (docs/FIDELITY.md: the API's start)")
    params = ServerParams()
    world = World(params, len(trace.player_names), trace.goalies)
    frozen = _tackle_freezes(trace, params)
    checked = 0
    for k in range(trace.steps):
        rows = [i for i in range(trace.requested.shape[1]) if np.isfinite(trace.requested[k, i]).all()]
        if not rows:
            continue
        compare._set(world, trace, k)
        asked = trace.commands[k].copy()
        asked[rows] = trace.requested[k, rows]
        sent = server_commands(asked, world)
        for i in rows:
            if frozen[k, i]:
                continue  # librcsc sends nothing while a tackle lasts; the server would ignore it
            ours, theirs = _as_turn_zero(sent[i]), _as_turn_zero(trace.commands[k, i])
            assert int(ours[0]) == int(theirs[0]), (trace.name, int(trace.cycles[k]), i, ours, theirs)
            assert ours[1:] == pytest.approx(theirs[1:], abs=0.05), (trace.name, int(trace.cycles[k]), i)
            checked += 1
    assert checked > 0 or trace.requested.size == 0 or not np.isfinite(trace.requested).any()


def _as_turn_zero(command: np.ndarray) -> np.ndarray:
    """HFO's API sends ``(turn 0)`` for NOOP: the same thing to the server."""
    if int(command[0]) == ActionType.NOOP:
        return np.array([float(ActionType.TURN), 0.0, 0.0])
    return command


# -- noise, by distribution (the traces are recorded without it) -----------------------------------
DRAWS = 4000


def _uniform_p(values, low, high) -> float:
    return stats.kstest(values, stats.uniform(loc=low, scale=high - low).cdf).pvalue


def _world(params, players, ball, ball_velocity=(0.0, 0.0), angles=None):
    world = World(params, len(players))
    world.set_state(np.array(ball, float), np.array(ball_velocity, float), np.array(players, float), angles or [0.0])
    return world


def test_turn_noise_scales_the_moment_by_one_plus_uniform_player_rand():
    """Player::turn: moment * (1 + U(-player_rand, player_rand)) / (1 + inertia_moment * speed)."""
    params = ServerParams(ball_rand=0.0)
    rng = np.random.default_rng(3)
    factors = []
    for _ in range(DRAWS):
        world = _world(params, [(-30.0, 0.0)], (0.0, 30.0))
        world.step(np.array([[ActionType.TURN, 0, 90]]), rng)
        factors.append(world.body_angle[0] / 90.0 - 1.0)
    assert _uniform_p(factors, -params.player_rand, params.player_rand) > 0.01
    assert max(np.abs(factors)) <= params.player_rand


def test_movement_noise_is_polar_with_length_up_to_rand_times_speed():
    """MPObject::noise: length U(0, ball_rand |u|), direction U(-pi, pi) (not per axis)."""
    params = ServerParams()
    rng = np.random.default_rng(4)
    speed = 2.0
    lengths, angles = [], []
    for _ in range(DRAWS):
        world = _world(params, [(-30.0, 0.0)], (0.0, 0.0), ball_velocity=(speed, 0.0))
        world.step(np.array([[ActionType.NOOP, 0, 0]]), rng)
        noise = world.velocity[0] / params.ball_decay - (speed, 0.0)
        lengths.append(math.hypot(*noise))
        angles.append(math.atan2(noise[1], noise[0]))
    assert _uniform_p(lengths, 0.0, params.ball_rand * speed) > 0.01
    assert _uniform_p(angles, -math.pi, math.pi) > 0.01


def _push_noise(params, command, ball, rng):
    """The noise a kick or tackle added to the ball's acceleration, and the noiseless push."""
    quiet = _world(params, [(0.0, 0.0)], ball)
    quiet.step(np.array([command]), None)
    world = _world(params, [(0.0, 0.0)], ball)
    world.step(np.array([command]), rng)
    return (world.velocity[0] - quiet.velocity[0]) / params.ball_decay


def test_kick_noise_is_polar_up_to_its_maximum():
    """Player::kick: length U(0, kick_rand * power/max_power * (pos_rate + speed_rate)), pos_rate
    0.5 + 0.25 (dir_diff / 180 + gap / kickable_margin), speed_rate 0.5 for a still ball."""
    params = ServerParams(player_rand=0.0, ball_rand=0.0)
    rng = np.random.default_rng(5)
    gap, ball_angle = 0.35, 90.0
    distance = params.player_size + params.ball_size + gap
    ball = (0.0, distance)
    noise = np.array([_push_noise(params, [ActionType.KICK, 50, 0], ball, rng) for _ in range(DRAWS)])
    position_rate = 0.5 + 0.25 * (ball_angle / 180.0 + gap / params.kickable_margin)
    most = params.kick_rand * 50 / params.max_power * (position_rate + 0.5)
    assert _uniform_p(np.hypot(*noise.T), 0.0, most) > 0.01
    assert _uniform_p(np.arctan2(noise[:, 1], noise[:, 0]), -math.pi, math.pi) > 0.01


def test_tackle_noise_is_polar_up_to_kick_rand_times_tackle_rand_factor():
    """Player::tackle: length U(0, kick_rand * tackle_rand_factor * (pos_rate + speed_rate)),
    pos_rate 0.5 + 0.5 (1 - fail probability). Only successful tackles are kept."""
    params = ServerParams(player_rand=0.0, ball_rand=0.0)
    rng = np.random.default_rng(6)
    ball = (0.5, 0.0)  # the failure probability is (0.5 / 2)^6: nearly 0
    fail = (0.5 / params.tackle_dist) ** params.tackle_exponent
    noise = []
    while len(noise) < DRAWS:
        # sideways (1.35 m/cycle): straight ahead the push is ball_accel_max, which would clip the noise
        pushed = _push_noise(params, [ActionType.TACKLE, 0, 90], ball, rng)
        if np.hypot(*pushed) < 1.0:  # a failed tackle leaves minus the whole push
            noise.append(pushed)
    noise = np.array(noise)
    most = params.kick_rand * params.tackle_rand_factor * (0.5 + 0.5 * (1.0 - fail) + 0.5)
    assert _uniform_p(np.hypot(*noise.T), 0.0, most) > 0.01
    assert _uniform_p(np.arctan2(noise[:, 1], noise[:, 0]), -math.pi, math.pi) > 0.01
