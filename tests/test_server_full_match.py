"""Full matches served over zenoh (``sim.server.MatchSession``): two ``touchline play-team``
processes, each one team's eleven seats in one bundle, play ``play_match``'s match cycle for cycle;
a team nobody brings is played by the fallback; bad actions are answered and never stop the match;
realtime mode paces the cycles."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from server_support import TOUCHLINE, Process, free_endpoint, start_server

from agents.client import JoinError
from agents.client.full_match import MatchSeatClient
from sim import match_log
from sim.match import LEFT, RIGHT
from sim.match_game import MatchGame, PlayerView
from sim.server import MatchConfig, MatchServer, MatchSession, ServeOptions
from sim.server.match_session import view_from_f64, view_from_json
from sim.trial import trial_seed
from teachers.teams import make_team

#: short halves (a goal in match 0 of seed 5: 1 : 0 after 589 cycles)
SHORT = {"half_time": 250, "kick_off_wait": 20, "seed": 5}


def _config(path, match: dict, serve: dict):
    def value(v):
        return json.dumps(v) if not isinstance(v, bool) else str(v).lower()

    lines = ["[match]", *(f"{k} = {value(v)}" for k, v in match.items())]
    lines += ["[serve]", *(f"{k} = {value(v)}" for k, v in serve.items())]
    path.write_text("\n".join(lines) + "\n")
    return path


def _team(endpoint: str, team: str, side: str, *extra: str) -> Process:
    return Process(TOUCHLINE + ["play-team", "--team", team, "--side", side, "--connect", endpoint, *extra])


def _serve(tmp_path, match: dict, teams: list[tuple[str, str]], serve: dict | None = None):
    """Serve ``match``, with one ``play-team`` process per (team, side); the results lines, the
    match logs (by match) and the team processes' outputs."""
    config = _config(tmp_path / "serve.toml", match, serve or {"deadline_ms": 30000})
    endpoint = free_endpoint()
    logs = tmp_path / "logs"
    players = [_team(endpoint, *team) for team in teams]  # first: they wait for the server
    server = start_server(
        config, endpoint, "--results", str(tmp_path / "results.jsonl"), "--match-logs", str(logs), "--quiet"
    )
    outputs = []
    try:
        assert server.finish(120) == 0, server.output
        for player in players:
            assert player.finish(30) == 0, player.output
            outputs.append(player.output)
    finally:
        for process in (server, *players):
            process.kill()
    results = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    return results, [match_log.read(logs / f"match_{r['trial']}.npz") for r in results], outputs


def _in_process(config: MatchConfig, k: int, left="formation", right="formation"):
    return match_log.play_logged_match(
        make_team(left), make_team(right), rules=config.rules, seed=trial_seed(config.seed, k)
    )


def test_two_team_clients_play_the_in_process_matches_cycle_for_cycle(tmp_path):
    """formation v formation, each team one process (the left one's views in "f64" blocks, the
    right one's as JSON): two matches (each team reset with the match's seed), the same score and
    the same state after every cycle as ``play_match``."""
    match = {**SHORT, "matches": 2}
    teams = [("formation", "left", "--encoding", "f64"), ("formation", "right", "--encoding", "json")]
    results, logs, outputs = _serve(tmp_path, match, teams)
    config = MatchConfig(**match)
    assert [r["trial"] for r in results] == [0, 1]
    for k, (result, log) in enumerate(zip(results, logs, strict=True)):
        record, expected = _in_process(config, k)
        assert result["score"] == list(record.score) and result["cycles"] == record.cycles, result
        assert result["seed"] == trial_seed(config.seed, k) and "agentless_seats" not in result
        assert match_log.compare(expected, log) == []  # every cycle's state, calls and commands
    assert results[0]["score"] == [1, 0]
    for output in outputs:
        assert "one bundle" in output and "late actions: 0" in output and "dropped" not in output, output
        assert f"{results[0]['cycles'] + results[1]['cycles']} cycles played" in output, output


def test_an_absent_team_is_played_by_the_fallback(tmp_path):
    """Only the left team comes; after ``wait_s`` the match starts and the fallback (formation)
    plays every right seat from the first cycle: formation v formation, as in-process."""
    match = {**SHORT, "seed": 2, "wait_s": 4.0, "fallback": "formation"}
    results, logs, outputs = _serve(tmp_path, match, [("formation", "left")])
    record, expected = _in_process(MatchConfig(**match), 0)
    assert results[0]["agentless_seats"] == list(range(11, 22))
    assert results[0]["score"] == list(record.score)
    assert match_log.compare(expected, logs[0]) == []
    assert "late actions: 0" in outputs[0] and f"{record.cycles} cycles played" in outputs[0], outputs[0]


def _errors(client, count: int, timeout: float = 10.0) -> list[dict]:
    end = time.monotonic() + timeout
    while len(client.errors) < count and time.monotonic() < end:
        time.sleep(0.005)
    return list(client.errors)


def test_bad_actions_are_answered_and_the_match_goes_on():
    """A raw seat (the left team's only player; the right one played in-process) sends malformed,
    NaN, unknown and out-of-place actions: each gets an error reply naming the problem, the seat's
    next valid action is played, and the match ends as a match does."""
    endpoint = free_endpoint()
    config = MatchConfig(half_time=20, kick_off_wait=10, left_players=1, right_players=1, seed=4)
    session = MatchSession(config)
    seats = [None, *session.team_policies(RIGHT, make_team("formation"))]
    options = ServeOptions(listen=(endpoint,), deadline_ms=5000)
    records: list = []
    with MatchServer(session, seats, options=options) as server:
        runner = threading.Thread(target=lambda: records.extend(server.run()), daemon=True)
        runner.start()
        with MatchSeatClient([endpoint], team="left", observation_encoding="json", wait_s=20) as client:
            seat = client.join()
            assert seat.kind == "match" and seat.reply["actions"]["MOVE"] == 6 and seat.goalie
            sent = 0
            moved_to = None
            while True:
                message = client.receive(timeout=20)
                if message.kind == "end" or message.status != "IN_GAME":
                    break
                view = view_from_json(message.observation)
                trial, cycle = message.trial, message.cycle

                def send(action, raw=None, trial=trial, cycle=cycle):
                    body = raw or json.dumps({"trial": trial, "cycle": cycle, "action": action}).encode()
                    client.send_raw(body)

                if cycle == 1:
                    assert abs(view.position[0] + 30.0) < 1.0 and abs(view.position[1] - 5.0) < 1.0, view
                bad = {
                    2: (None, b'{"trial": 0, "cycle": 2, "action": [0, NaN, 0]}', "not_finite"),
                    3: (["FLY"], None, "unknown_action"),
                    4: (["MOVE", 99.0, 0.0], None, "out_of_range"),
                    5: ({"dash": 1}, None, "wrong_type"),
                    6: (None, b"not json", "not_json"),
                }.get(cycle)
                if bad is not None:
                    send(bad[0], bad[1])
                    sent += 1
                    error = _errors(client, sent)[-1]
                    assert error["error"] == bad[2] and error["cycle"] == cycle, error
                if cycle > 6 and view.mode.name != "BEFORE_KICK_OFF" and moved_to is None:
                    send(["MOVE", 0.0, 0.0])  # after the kick-off's start: refused
                    sent += 1
                    moved_to = _errors(client, sent)[-1], view.mode.log_name
                send(["MOVE", -30.0, 5.0] if cycle == 0 else ["DASH", 50.0, 0.0])
        runner.join(30)
    assert moved_to is not None and moved_to[0]["error"] == "illegal_move" and moved_to[1] in moved_to[0]["detail"]
    details = [error["detail"] for error in client.errors]
    assert "NaN" in details[0] and "FLY" in details[1] and "x = 99" in details[2], details
    summary = records[0].summary()
    assert summary["cycles"] >= 2 * config.half_time and client.error_counts.get("late", 0) == 0, summary
    assert server.status()["seats"][0]["errors"].keys() >= {"not_finite", "unknown_action", "illegal_move"}


def test_realtime_mode_paces_the_cycles(tmp_path):
    """Realtime at 100 ms: a short match (29 cycles) with one team client, the other team in-process;
    the cycles come every 100 ms (20 cycles take at least 1.9 s) and the team keeps up."""
    endpoint = free_endpoint()
    config = MatchConfig(half_time=10, kick_off_wait=5, seed=1, right="formation")
    session = MatchSession(config)
    seats = [None] * 11 + session.team_policies(RIGHT, make_team("formation"))
    stamps: list[float] = []
    options = ServeOptions(listen=(endpoint,), mode="realtime", cycle_ms=100)
    team = _team(endpoint, "formation", "left")
    try:
        with MatchServer(
            session, seats, options=options, sink=lambda record: stamps.append(time.monotonic())
        ) as server:
            records = server.run()
            late = sum(row["late"] for row in server.status()["seats"])
        assert team.finish(30) == 0, team.output
    finally:
        team.kill()
    cycles = records[0].cycles
    assert cycles == len(stamps) == 29
    assert stamps[20] - stamps[0] >= 1.9, stamps
    assert stamps[-1] - stamps[0] < 0.1 * (cycles - 1) * 2.0, stamps  # pacing, not just slowness
    assert late <= 3, (late, team.output)


def _same_view(served: PlayerView, expected: PlayerView) -> None:
    for name in PlayerView.__dataclass_fields__:
        got, want = getattr(served, name), getattr(expected, name)
        if isinstance(want, np.ndarray) or isinstance(got, np.ndarray):
            assert got is not None and want is not None, name
            assert np.asarray(got).shape == np.asarray(want).shape and np.array_equal(got, want), (name, got, want)
            assert np.asarray(got).dtype == np.asarray(want).dtype, name
        else:
            assert got == want, (name, got, want)


def test_an_f64_seat_gets_the_in_process_views():
    """A seat joined with ``observation_encoding="f64"`` (1 v 1, the right player in-process): every
    view it rebuilds with ``view_from_f64`` is the in-process game's view of that cycle, to the bit
    (positions, beliefs, the ball's absence, the play mode), the seed its team's."""
    endpoint = free_endpoint()
    config = MatchConfig(half_time=40, kick_off_wait=10, left_players=1, right_players=1, seed=3)
    session = MatchSession(config)
    seats = [None, *session.team_policies(RIGHT, make_team("formation"))]
    seed = trial_seed(config.seed, 0)
    game, right = MatchGame(1, 1, config.rules, seed=seed), make_team("formation")
    right.reset(RIGHT, 1, seed + 1)
    records: list = []
    checked = unseen = 0
    with MatchServer(session, seats, options=ServeOptions(listen=(endpoint,), deadline_ms=5000)) as server:
        runner = threading.Thread(target=lambda: records.extend(server.run()), daemon=True)
        runner.start()
        with MatchSeatClient([endpoint], team="left", observation_encoding="f64", wait_s=20) as client:
            seat = client.join()
            assert seat.reply["observation"]["encoding"] == "f64"
            assert seat.reply["observation"]["fields"][:2] == ["index", "goalie"]
            while True:
                message = client.receive(timeout=20)
                if message.kind == "end" or message.status != "IN_GAME":
                    break
                assert message.seed == seed
                view = view_from_f64(message.observation)
                _same_view(view, game.views(LEFT)[0])
                checked, unseen = checked + 1, unseen + (view.ball is None)
                action = [5, 0.0, 0.0] if message.cycle % 3 else [0, 60.0, 0.0]  # NOOP, a dash now and then
                client.send_raw(json.dumps({"trial": message.trial, "cycle": message.cycle, "action": action}).encode())
                game.step([session.parse_action(action, None)], right.act(game.views(RIGHT)))
        runner.join(30)
    assert checked == records[0].cycles and checked >= 2 * config.half_time, (checked, records)
    assert client.error_counts.get("late", 0) == 0


def test_an_unknown_encoding_is_refused_naming_the_full_match_ones():
    endpoint = free_endpoint()
    config = MatchConfig(half_time=10, left_players=1, right_players=1)
    session = MatchSession(config)
    seats = [None, *session.team_policies(RIGHT, make_team("formation"))]
    with MatchServer(session, seats, options=ServeOptions(listen=(endpoint,))):
        with MatchSeatClient([endpoint], team="left", observation_encoding="f32", wait_s=20) as client:
            with pytest.raises(JoinError) as refused:
                client.join()
    assert refused.value.code == "wrong_schema"
    assert "'json', 'f64'" in str(refused.value)
