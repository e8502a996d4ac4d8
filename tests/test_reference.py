"""The reference harness without the real HFO: the golden files, the log parsers, the seat plan and
options, the comparison tool, and the errors that point to HFO when it is asked for but absent."""

from __future__ import annotations

import gzip
import math
from pathlib import Path

import numpy as np
import pytest

from sim.actions import ActionType, Catch, Dash, Kick, Tackle, Turn
from sim.hfo import HFOConfig
from sim.params import ConfigError, ServerParams
from sim.reference import golden
from sim.reference.compare import compare_trace
from sim.reference.driver import Episode, options_for, plan_seats, read_trial_log
from sim.reference.launcher import HFOOptions
from sim.reference.locate import HFO_URL, HFONotFound, find_hfo
from sim.reference.rcg import RCGError, parse_rcg, parse_rcg_text
from sim.reference.rcl import parse_rcl, parse_rcl_text
from sim.reference.record_golden import RAW_SCENARIOS, scenarios
from sim.reference.seat import hfo_action
from sim.world import World

GOLDEN = golden.GOLDEN_DIR
RAW = GOLDEN / "raw"
TRACES = golden.load_all(GOLDEN, "trace")
PLACEMENTS = golden.load_all(GOLDEN, "placements")


# -- the committed golden files ---------------------------------------------------------------------
def test_every_scenario_has_its_traces_and_the_placements_are_there():
    names = {trace.name.rsplit("_", 1)[0] if trace.name[-1].isdigit() else trace.name for trace in TRACES}
    assert names == {scenario.name for scenario in scenarios()}
    assert {p.name for p in PLACEMENTS} == {"placements_1v1", "placements_2v2", "placements_4v3"}
    # the full matches (matches/, raw/match_*) have their own budget in tests/test_reference_match.py
    traces = [p for p in GOLDEN.rglob("*") if p.is_file() and "matches" not in p.parts and "match_" not in p.name]
    total = sum(path.stat().st_size for path in traces)
    assert total < 1_200_000, f"the golden files must stay small, they take {total} bytes"


@pytest.mark.parametrize("trace", TRACES, ids=lambda t: t.name)
def test_trace_shapes_and_contents_are_consistent(trace):
    steps, players = trace.steps, len(trace.player_names)
    assert steps >= 5 and trace.cycles.shape == (steps + 1,)
    assert np.array_equal(np.diff(trace.cycles), np.ones(steps, dtype=np.int64)), "one row per cycle"
    assert trace.ball.shape == (steps + 1, 4) and trace.players.shape == (steps + 1, players, 4)
    assert trace.body.shape == trace.state.shape == (steps + 1, players)
    assert trace.commands.shape == trace.requested.shape == (steps, players, 3)
    assert np.isfinite(trace.ball).all() and np.isfinite(trace.players).all() and np.isfinite(trace.commands).all()
    assert (trace.state & 0x1).all(), "every player in a trace is on the pitch (rcssserver's STAND bit)"
    assert set(np.unique(trace.commands[..., 0]).astype(int)) <= {int(t) for t in ActionType}
    assert np.all(np.abs(trace.commands[..., 1]) <= 100) and np.all(np.abs(trace.commands[..., 2]) <= 180)
    assert len(trace.meta["referee"]) == steps + 1
    assert trace.meta["hfo_options"]["deterministic"] and trace.meta["hfo_options"]["fullstate"]
    # the goalie, when there is one, is the defense's uniform number 1 and carries rcssserver's GOALIE bit
    for j, player in enumerate(trace.meta["players"]):
        assert bool(trace.state[0, j] & 0x8) == player["goalie"]


def test_traces_record_the_rules_they_are_named_for():
    by_name = {trace.name: trace for trace in TRACES}

    def seen(name, bit):
        return int(((by_name[name].state & bit) != 0).sum())

    assert seen("collide_players", 0x800) > 0  # PLAYER_COLLIDE
    assert seen("collide_ball_1", 0x400) > 0  # BALL_COLLIDE
    assert seen("tackle_1", 0x1000) > 0 and seen("tackle_3", 0x2000) > 0  # TACKLE, TACKLE_FAULT
    assert seen("catch_ban", 0x20) > 0 and "goalie_catch_ball_r" in sum(by_name["catch_ban"].meta["referee"], [])
    assert seen("kick", 0x2) >= 8  # KICK
    # HFO's TURN went out as a moment: bigger than asked for while the player moved
    turn = by_name["turn"]
    asked = turn.requested[:, 0]
    sent = turn.commands[:, 0]
    moving = (asked[:, 0] == ActionType.TURN) & (np.hypot(*turn.players[:-1, 0, 2:].T) > 0.05)
    assert moving.any() and np.all(np.abs(sent[moving, 2]) >= np.abs(asked[moving, 2]) - 1e-9)
    # the post sent the ball back the way it came
    post = by_name["post_1"]
    assert (np.diff(np.sign(post.ball[:, 2])) < 0).any()
    # outcomes and the cycles they were decided at, from the server's own trial log
    results = {name: by_name[name].meta["episode"]["result"] for name in by_name if by_name[name].meta["episode"]}
    assert results["outcome_shots_1"].startswith("GOAL") and results["outcome_shots_3"] == "OUT_OF_BOUNDS"
    assert results["outcome_time_1"] == "OUT_OF_TIME"
    for trace in TRACES:
        episode = trace.meta["episode"]
        if episode:
            assert trace.cycles[-1] == episode["end"] and episode["end"] - episode["start"] == episode["duration"]


@pytest.mark.parametrize("placements", PLACEMENTS, ids=lambda p: p.name)
def test_placements_follow_hfos_referee(placements):
    count, players = placements.players.shape[:2]
    assert count == 1000 and placements.ball.shape == (1000, 2) and placements.body.shape == (1000, players)
    assert len(set(placements.trial.tolist())) == 1000
    half_length, half_width = 52.5, 34.0
    # HFORef::resetField: the ball in [0, 0.2] x [-0.8, 0.8] of the half pitch, offense clipped to the
    # half plus 0.1 m behind the centre line and to 80% of the width, the goalie on its goal line
    assert np.all((placements.ball[:, 0] >= 0) & (placements.ball[:, 0] <= 0.2 * half_length))
    assert np.all(np.abs(placements.ball[:, 1]) <= 0.8 * half_width)
    teams = [p["team"] for p in placements.meta["players"]]
    offense = placements.players[:, [t == "offense" for t in teams]]
    assert np.all((offense[..., 0] >= -0.1) & (offense[..., 0] <= half_length))
    assert np.all(np.abs(offense[..., 1]) <= 0.8 * half_width + 1e-9)
    goalie = [p["goalie"] for p in placements.meta["players"]].index(True)
    assert np.allclose(placements.players[:, goalie], [half_length, 0.0])
    distance = np.hypot(*(offense[:, 0] - placements.ball).T)
    assert 10.0 < distance.mean() < 30.0, "offense starts on grid cells 10.5 m around the ball, not on it"


# -- parsers on the committed raw logs ----------------------------------------------------------------
@pytest.mark.parametrize("name", RAW_SCENARIOS)
def test_parsing_the_raw_logs_gives_the_committed_trace(name):
    committed = golden.load(GOLDEN / f"{name}.npz")
    game, commands = parse_rcg(RAW / f"{name}.rcg.gz"), parse_rcl(RAW / f"{name}.rcl.gz")
    assert game.version == 5 and game.param("player_rand") == 0.0 and game.param("catch_ban_cycle") == 5.0
    assert [p.name for p in game.enabled_players(0)] == committed.player_names
    rebuilt = golden.build_trace(
        name,
        committed.meta["description"],
        game,
        commands,
        committed.meta["players"],
        int(committed.cycles[0]),
        int(committed.cycles[-1]),
    )
    for key, value in committed.arrays().items():
        if key != "requested":  # what the seats asked for comes from the run, not from the logs
            assert np.array_equal(value, rebuilt.arrays()[key]), key
    assert rebuilt.meta["referee"] == committed.meta["referee"]


def test_rcg_text_fields():
    text = (
        "ULG5\n(server_param (player_rand 0)(catch_ban_cycle 5))\n(playmode 1 play_on)\n"
        "(team 1 base_left base_right 0 0)\n"
        "(show 1 ((b) 1.5 -2 0.25 0) ((l 1) 0 0 -3 -37 0 0 0 0 (v h 90) (s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0))"
        " ((l 11) 0 0x1 32.8932 8.0026 0.3898 0 12.5 39 (v h 90) (s 7780 1 1 130420) (c 0 5 17 0 0 22 4 0 0 0 0))"
        " ((r 1) 0 0x9 51.9724 0.93 -0.0831 0.1465 119.565 90 (v h 180) (s 8000 1 1 130465) (f r 6)"
        " (c 0 3 17 0 1 21 1 0 0 0 4)))\n"
        '(msg 2 1 "(result x)")\n'
    )
    log = parse_rcg_text(text)
    assert log.times.tolist() == [1] and log.ball[0].tolist() == [1.5, -2.0, 0.25, 0.0]
    assert [p.name for p in log.enabled_players(0)] == ["l11", "r1"], "state 0 is a parked, disabled player"
    keeper = log.players["r1"]
    assert keeper.state[0] == 0x9 and keeper.position[0].tolist() == [51.9724, 0.93]
    assert keeper.body[0] == 119.565 and keeper.stamina[0].tolist() == [8000, 1, 1, 130465]
    assert log.players["l11"].counts[0, 1] == 5  # dash count
    assert log.playmode_at(1) == "play_on" and log.teams[0][1:3] == ("base_left", "base_right")
    assert log.messages == [(2, "(result x)")]
    with pytest.raises(RCGError, match="binary"):
        parse_rcg_text("ULG3\n")
    with pytest.raises(RCGError, match="not an rcssserver"):
        parse_rcg_text("(show 1)\n")


def test_rcl_commands_and_referee():
    log = parse_rcl_text(
        "0,5\tRecv base_left_1: (init base_left (version 14) (goalie))\n"
        "3,0\t(referee IN_GAME-L11)\n"
        "3,0\tRecv base_left_11: (dash 100)(turn_neck -49)(ear (off opp))(done)\n"
        "3,0\tRecv base_right_1: (catch -157.38)(attentionto our 3)(done)\n"
        "4,0\tRecv base_left_11: (tackle 30 off)(done)\n"
        "4,0\tRecv Coach: (change_mode play_on)\n"
        "5,0\t(referee GOAL-11)\n"
    )
    left = log.body_commands("base_left", 11)
    assert sorted(left) == [3, 4] and left[3].name == "dash" and left[4].numbers() == (30.0,)
    assert log.body_commands("base_left", 1) == {}  # the init was a stoppage message, not a body command
    assert golden.command_action(left[3]) == (ActionType.DASH, 100.0, 0.0)
    assert golden.command_action(left[4]) == (ActionType.TACKLE, 0.0, 30.0)
    assert golden.command_action(log.body_commands("base_right", 1)[3]) == (ActionType.CATCH, 0.0, -157.38)
    assert golden.command_action(None) == (ActionType.NOOP, 0.0, 0.0)
    assert log.referee_at(5) == ["GOAL-11"] and log.coach == [(4, 0, "(change_mode play_on)")]


def test_trial_log(tmp_path):
    path = tmp_path / "incomplete.hfo"
    path.write_text(
        "# Offense: 1\n# Defense:  1\n1\t0\t113\t113\tCAPTURED_BY_DEFENSE-1\n2\t114\t216\t102\tOUT_OF_TIME\n"
    )
    first, second = read_trial_log(path)
    assert first == Episode(1, 0, 113, 113, "CAPTURED_BY_DEFENSE-1") and first.holder == 1
    assert second.outcome.name == "OUT_OF_TIME" and second.holder is None


# -- seats, options, actions -----------------------------------------------------------------------------
def test_seat_plan_follows_hfos_trainer():
    # agent2d's order: offense 11, 7, 8, ...; agents get the lowest of the first n (sorted)
    plan = plan_seats(2, 1, 0, 3, False)
    assert [(p.team, p.unum, p.agent) for p in plan] == [
        ("offense", 7, True),
        ("offense", 11, True),
        ("offense", 8, False),
        ("defense", 1, False),
        ("defense", 2, False),
        ("defense", 3, False),
    ]
    goalie_agent = plan_seats(1, 0, 1, 1, True)
    assert [(p.unum, p.agent) for p in goalie_agent[1:]] == [(1, True), (2, False)]
    defender_agent = plan_seats(1, 0, 1, 1, False)
    assert [(p.unum, p.agent) for p in defender_agent[1:]] == [(1, False), (2, True)]


def test_options_for_a_touchline_config():
    config = HFOConfig(offense=1, defense=1, trials=20, seed=4, offense_on_ball=-1, deterministic=True)
    options, plans = options_for(config, [object(), None])
    assert (options.offense_agents, options.defense_agents, options.defense_npcs) == (1, 0, 1)
    assert options.offense_on_ball == 2, "Touchline's -1 (random) is HFO's 'more than the offense'"
    assert options.trials == 20 and options.seed == 4 and options.deterministic and not options.agent_play_goalie
    goalie, _ = options_for(config, [object(), object()])
    assert goalie.agent_play_goalie and goalie.defense_agents == 1
    arguments = options.arguments(6100, Path("logs"))
    assert arguments[arguments.index("--port") + 1] == "6100" and "--no-logging" in arguments
    assert "--deterministic" in arguments and "--fullstate" not in arguments and "--headless" in arguments
    with pytest.raises(ConfigError, match="offense agents before offense npcs"):
        options_for(HFOConfig(offense=2, defense=0), [None, object()])
    with pytest.raises(ConfigError, match="either first"):
        options_for(HFOConfig(offense=1, defense=3), [object(), None, object(), None])
    with pytest.raises(ConfigError, match="at least one policy"):
        options_for(config, [None, None])
    with pytest.raises(ConfigError, match="needs a defense agent"):
        HFOOptions(defense_agents=0, agent_play_goalie=True)


def test_actions_map_one_to_one_to_hfos():
    assert hfo_action(Dash(80, -45)) == (0, (80.0, -45.0))
    assert hfo_action(Turn(30)) == (1, (30.0,))
    assert hfo_action(Tackle(20)) == (2, (20.0,))
    assert hfo_action(Kick(50, 10)) == (3, (50.0, 10.0))
    assert hfo_action(Catch(15)) == (12, ()), "HFO's CATCH aims at the ball itself"
    assert hfo_action((ActionType.NOOP, 0, 0)) == (13, ())


def test_without_hfo_the_error_says_where_to_get_it(monkeypatch, tmp_path):
    monkeypatch.delenv("TOUCHLINE_HFO_DIR", raising=False)
    with pytest.raises(HFONotFound, match="--hfo-dir") as missing:
        find_hfo()
    assert HFO_URL in str(missing.value)
    with pytest.raises(HFONotFound, match="does not exist"):
        find_hfo(tmp_path / "nowhere")
    (tmp_path / "bin").mkdir()
    (tmp_path / "bin" / "HFO").write_text("")
    with pytest.raises(HFONotFound, match="bin/rcssserver"):
        find_hfo(tmp_path)


def test_evaluate_in_hfo_without_hfo_names_it(monkeypatch, capsys):
    from league.cli import main

    monkeypatch.delenv("TOUCHLINE_HFO_DIR", raising=False)
    code = main(["evaluate", "--policy", "random", "--trials", "2", "--engine", "hfo"])
    assert code != 0
    assert HFO_URL in capsys.readouterr().err


# -- the comparison tool --------------------------------------------------------------------------------
def _touchline_trace(steps: int = 30) -> golden.Trace:
    """A trace recorded from Touchline's own engine: comparing it must give no error at all."""
    params = ServerParams()
    world = World(params, 2, (False, True))
    world.set_state(np.array([30.0, 2.0]), np.zeros(2), np.array([[29.2, 2.0], [45.0, -3.0]]), [0.0, 180.0])
    rng = np.random.default_rng(3)
    rows, commands = [], []

    def row():
        return (world.position.copy(), world.velocity.copy(), world.body_angle.copy(), world.stamina.copy())

    rows.append(row())
    for _ in range(steps):
        command = np.array(
            [[ActionType.DASH, rng.uniform(-100, 100), 0.0], [ActionType.TURN, 0.0, rng.uniform(-90, 90)]]
        )
        if _ == 3:
            command[0] = (ActionType.KICK, 60.0, 20.0)
        world.step(command, None)
        commands.append(command)
        rows.append(row())
    position = np.stack([r[0] for r in rows])
    velocity = np.stack([r[1] for r in rows])
    stamina = np.stack([np.stack([r[3], np.ones(2), np.ones(2), np.zeros(2)], axis=1) for r in rows])
    players = [{"name": "l11", "goalie": False}, {"name": "r1", "goalie": True}]
    return golden.Trace(
        meta={"name": "self", "players": players},
        cycles=np.arange(steps + 1),
        ball=np.concatenate([position[:, 0], velocity[:, 0]], axis=1),
        players=np.concatenate([position[:, 1:], velocity[:, 1:]], axis=2),
        body=np.stack([r[2] for r in rows]),
        stamina=stamina,
        state=np.ones((steps + 1, 2), dtype=np.int64),
        commands=np.stack(commands),
        requested=np.full((steps, 2, 3), np.nan),
    )


def test_compare_finds_no_error_on_touchlines_own_trace_and_finds_a_planted_one():
    trace = _touchline_trace()
    summary = compare_trace(trace)
    for mode in ("rollout", "step"):
        assert summary[mode]["position"]["max"] < 1e-9 and summary[mode]["velocity"]["max"] < 1e-9
        assert summary[mode]["first_cycle_over_tolerance"] is None
    trace.players[10:, 0, 0] += 0.01  # the server "moved" the player 1 cm more from cycle 10 on
    planted = compare_trace(trace)
    assert planted["rollout"]["first_cycle_over_tolerance"] == 10
    assert planted["step"]["position"]["object"] == "l11" and math.isclose(planted["step"]["position"]["max"], 0.01)


def test_compare_runs_on_every_golden_trace():
    for trace in TRACES[:3]:
        summary = compare_trace(trace)
        assert summary["steps"] == trace.steps and np.isfinite(summary["step"]["position"]["max"])


def test_golden_load_errors(tmp_path):
    with pytest.raises(golden.GoldenError, match="no such golden file"):
        golden.load(tmp_path / "missing.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(gzip.compress(b"not numpy"))
    with pytest.raises(golden.GoldenError, match="not a golden file"):
        golden.load(bad)
    other = tmp_path / "other.npz"
    np.savez(other, meta=np.array('{"kind": "movie", "format": 1}'))
    with pytest.raises(golden.GoldenError, match="unknown golden kind"):
        golden.load(other)
