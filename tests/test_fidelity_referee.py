"""HFO's placement and referee against the real server's golden traces (tests/golden, no HFO needed):
the placements' distributions, and every recorded trial's outcome, end cycle and per-cycle holder
from the server's own states. The rules, their sources and these tests: docs/FIDELITY.md."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from sim.geometry import PITCH
from sim.hfo import HFOConfig, HFOGame, Outcome, Referee, judge_states, trial_seed
from sim.params import ServerParams
from sim.reference import golden

TRACES = golden.load_all(golden.GOLDEN_DIR, "trace")
PLACEMENTS = {p.name: p for p in golden.load_all(golden.GOLDEN_DIR, "placements")}
SIZES = {"1v1": (1, 1), "2v2": (2, 2), "4v3": (4, 3)}
#: the run seed of the Touchline placements compared, chosen once (never searched)
SEED = 10
#: KS comparisons over the three team sizes: ball x, y; x, y (and distance for the offense) of every
#: player but the goalie (always at the goal's centre)
COMPARISONS = sum(2 + 3 * offense + 2 * (defense - 1) for offense, defense in SIZES.values())
#: the family of comparisons indistinguishable at 0.01: each p above 0.01 / COMPARISONS (Bonferroni)
ALPHA = 0.01


def touchline_placements(offense: int, defense: int, count: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    game = HFOGame(HFOConfig(offense=offense, defense=defense))
    balls, players = np.empty((count, 2)), np.empty((count, offense + defense, 2))
    for trial in range(count):
        game.reset(trial_seed(SEED, trial))
        balls[trial], players[trial] = game.world.position[0], game.world.position[1:]
    return balls, players


def ks_pvalues(offense: int, balls, players, golden_balls, golden_players) -> dict[str, float]:
    p = {f"ball {axis}": stats.ks_2samp(balls[:, a], golden_balls[:, a]).pvalue for a, axis in enumerate("xy")}
    for j in range(players.shape[1]):
        if j == offense:
            continue  # the goalie: always (52.5, 0), checked exactly below
        name = f"offense {j + 1}" if j < offense else f"defense {j - offense + 1}"
        for a, axis in enumerate("xy"):
            p[f"{name} {axis}"] = stats.ks_2samp(players[:, j, a], golden_players[:, j, a]).pvalue
        if j < offense:
            ours, theirs = players[:, j] - balls, golden_players[:, j] - golden_balls
            p[f"{name} distance"] = stats.ks_2samp(np.hypot(*ours.T), np.hypot(*theirs.T)).pvalue
    return p


# -- placement -------------------------------------------------------------------------------------
@pytest.mark.parametrize("size", SIZES)
def test_placements_are_indistinguishable_from_hfos(size):
    offense, defense = SIZES[size]
    recorded = PLACEMENTS[f"placements_{size}"]
    assert len(recorded.trial) == 1000
    balls, players = touchline_placements(offense, defense)
    p = ks_pvalues(offense, balls, players, recorded.ball, recorded.players)
    failing = {name: round(value, 5) for name, value in p.items() if value <= ALPHA / COMPARISONS}
    assert not failing, f"{size}: placements differ from HFO's (two-sample KS p): {failing}; all: {p}"
    assert np.all(recorded.players[:, offense] == (PITCH.half_length, 0.0))
    assert np.all(players[:, offense] == (PITCH.half_length, 0.0))


def test_the_placement_test_tells_the_old_disc_placement_apart():
    """The KS test has the power to see a wrong rule: Touchline's former placement (offense uniform
    in a 10.5 m disc around the ball) is rejected far below the threshold."""
    recorded = PLACEMENTS["placements_1v1"]
    rng = np.random.default_rng(SEED)
    radius = PITCH.offense_cell * np.sqrt(rng.uniform(size=1000))
    p = stats.ks_2samp(radius, np.hypot(*(recorded.players[:, 0] - recorded.ball).T)).pvalue
    assert p < 1e-50


def test_an_on_ball_placement_is_hfos_to_the_last_digit():
    """The traces of a second or later trial start at the server's placement: with the ball range a
    point, Touchline places the ball, the player on it and the goalie where the server did, with
    every velocity zero and stamina full."""
    checked = on_ball_checked = 0
    for trace in TRACES:
        options, episode = trace.meta["hfo_options"], trace.meta["episode"]
        if int(trace.cycles[0]) != episode["start"]:
            continue  # a first trial: its placement show is not in the log
        if options["ball_x_min"] != options["ball_x_max"] or options["ball_y_min"] != options["ball_y_max"]:
            continue  # a drawn ball (the goalie trials)
        offense = sum(p["team"] == "offense" for p in trace.meta["players"])
        config = HFOConfig(
            offense=offense,
            defense=len(trace.meta["players"]) - offense,
            offense_on_ball=options["offense_on_ball"],
            ball_x_min=options["ball_x_min"],
            ball_x_max=options["ball_x_max"],
            ball_y_min=options["ball_y_min"],
            ball_y_max=options["ball_y_max"],
        )
        game = HFOGame(config)
        game.reset(trial_seed(SEED, checked))
        world = game.world
        assert np.allclose(world.position[0], trace.ball[0, :2], atol=1e-4), trace.name
        assert np.all(world.velocity == 0.0) and np.all(trace.ball[0, 2:] == 0) and np.all(trace.players[0, :, 2:] == 0)
        assert np.all(world.stamina == game.params.stamina_max)
        if options["offense_on_ball"] > 0:
            on_ball = options["offense_on_ball"] - 1
            assert np.allclose(world.position[1 + on_ball], trace.players[0, on_ball, :2], atol=1e-4), trace.name
            on_ball_checked += 1
        if config.defense:
            assert np.allclose(world.position[1 + offense], trace.players[0, offense, :2]), trace.name
        checked += 1
    assert checked >= 9 and on_ball_checked >= 8


# -- the referee on the server's own states --------------------------------------------------------
def trace_config(trace) -> HFOConfig:
    """The trace's trial limits (HFO's -1: no limit)."""
    options = trace.meta["hfo_options"]
    offense = sum(p["team"] == "offense" for p in trace.meta["players"])
    unlimited = 10**9
    return HFOConfig(
        offense=offense,
        defense=len(trace.meta["players"]) - offense,
        frames_per_trial=options["frames_per_trial"] if options["frames_per_trial"] > 0 else unlimited,
        untouched_time=options["untouched_time"] if options["untouched_time"] > 0 else unlimited,
    )


def trace_states(trace) -> tuple[np.ndarray, np.ndarray, list]:
    """Ball and player positions from the placement on, and the referee's calls per cycle. A first
    trial's trace starts one cycle after its placement (the game log's first show): the placement's
    ball stands in as the point of the trace's ball range nearest to cycle 1's ball (the one point of
    a fixed range; for a drawn one, a point of the range is all cycle 1's judgement depends on: inside
    the half and far from the goal line). The players' placement is not judged."""
    options, episode = trace.meta["hfo_options"], trace.meta["episode"]
    balls, players, calls = trace.ball[:, :2], trace.players[:, :, :2], list(trace.meta["referee"])
    if int(trace.cycles[0]) == episode["start"] + 1:
        low = np.array([options["ball_x_min"] * PITCH.half_length, options["ball_y_min"] * PITCH.half_width])
        high = np.array([options["ball_x_max"] * PITCH.half_length, options["ball_y_max"] * PITCH.half_width])
        placed = np.clip(balls[0], low, high)
        balls, players, calls = np.vstack([placed, balls]), np.concatenate([players[:1], players]), [[]] + calls
    assert int(trace.cycles[-1]) == episode["end"]
    return balls, players, calls


@pytest.mark.parametrize("trace", TRACES, ids=[t.name for t in TRACES])
def test_the_outcome_and_its_cycle_are_the_servers(trace):
    """The same outcome at the same cycle, ``cycles`` being HFO's trial duration (end - start)."""
    balls, players, _ = trace_states(trace)
    episode = trace.meta["episode"]
    outcome, cycle = judge_states(trace_config(trace), balls, players)
    assert (outcome.name, cycle) == (episode["result"].split("-")[0], episode["duration"])


@pytest.mark.parametrize("trace", TRACES, ids=[t.name for t in TRACES])
def test_the_holder_is_the_servers_every_cycle(trace):
    """The server calls IN_GAME-<side><unum> of the ball's holder every judged cycle: the same
    player is Touchline's holder (the scan order, the kickable area, who keeps the ball)."""
    balls, players, calls = trace_states(trace)
    names = [p["name"][0].upper() + p["name"][1:] for p in trace.meta["players"]]
    referee = Referee(trace_config(trace), ServerParams())
    referee.start(balls[0])
    for cycle in range(1, len(balls) - 1):
        assert referee.judge(cycle, balls[cycle], players[cycle]) == Outcome.IN_GAME
        holder = "U-1" if referee.holder is None else names[referee.holder]
        assert [c for c in calls[cycle] if c.startswith("IN_GAME-")] == [f"IN_GAME-{holder}"], (trace.name, cycle)
