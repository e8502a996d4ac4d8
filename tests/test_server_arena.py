"""Arena sessions on the match server, with real processes and zenoh sessions on free loopback ports:
a client process playing the grid teacher on its mirror, frames over the network equal to the
in-process env's, bad arena actions answered with error replies that name the problem."""

from __future__ import annotations

import json
import time

import gymnasium as gym
import numpy as np
from server_support import TOUCHLINE, Process, free_endpoint, open_session, query_json, start_server

import teachers  # noqa: F401 - registers the ids
from agents.client import Client
from sim.hfo import trial_seed
from sim.server import PROTOCOL_VERSION, Keys
from teachers.navigation import GridTeacher


def write_arena_config(path, arena: dict, serve: dict | None = None, seat: str = "remote"):
    lines = ["[arena]"] + [f"{key} = {json.dumps(value)}" for key, value in arena.items()]
    lines += ["[serve]"] + [f"{key} = {json.dumps(value)}" for key, value in (serve or {}).items()]
    lines += ["[seats]", f"arena = {json.dumps(seat)}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def in_process_grid(rounds: int, seed: int, **kwargs) -> list[tuple[str, int]]:
    env = gym.make("touchline/Grid-v0", **kwargs)
    teacher = GridTeacher(env)
    played = []
    for i in range(rounds):
        env.reset(seed=trial_seed(seed, i))
        teacher.reset(None, seed=trial_seed(seed, i))
        steps, terminated, truncated = 0, False, False
        while not (terminated or truncated):
            _, _, terminated, truncated, _ = env.step(teacher.act(None))
            steps += 1
        played.append(("SUCCESS" if terminated else "TIMEOUT", steps))
    return played


def test_a_client_process_playing_the_grid_teacher_reaches_every_target(tmp_path):
    rounds, seed = 6, 3
    config = write_arena_config(
        tmp_path / "grid.toml", {"task": "Grid", "size": 5, "start": 7, "target": 19, "rounds": rounds, "seed": seed}
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    agent = Process(TOUCHLINE + ["play", "--policy", "grid-teacher", "--connect", endpoint])
    try:
        assert agent.finish(60) == 0, agent.output
        assert server.finish(30) == 0, server.output
    finally:
        agent.kill()
        server.kill()
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    expected = in_process_grid(rounds, seed, size=5, start=7, target=19)
    assert [(r["outcome"], r["steps"]) for r in served] == expected
    assert all(outcome == "SUCCESS" for outcome, _ in expected) and expected[0][1] == 4  # cell 7 -> 19: 2 + 2
    assert [r["seed"] for r in served] == [trial_seed(seed, i) for i in range(rounds)]
    assert f"SUCCESS {rounds}; late actions: 0" in agent.output
    assert "steps per round: " + " ".join(str(steps) for _, steps in expected) in agent.output


def test_room_frames_over_the_network_equal_the_in_process_frames(tmp_path):
    rounds, seed, limit = 2, 5, 40
    config = write_arena_config(
        tmp_path / "room.toml", {"task": "touchline/RoomFlag-v0", "step_limit": limit, "rounds": rounds, "seed": seed}
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    received: dict[int, list[np.ndarray]] = {}
    actions: dict[int, list[int]] = {}
    try:
        with Client([endpoint]) as client:
            seat = client.join()
            assert seat.kind == "arena" and seat.spec is None
            assert seat.layout["shape"] == [90, 120] and seat.layout["dtype"] == "uint8"
            while True:
                message = client.receive(timeout=30)
                if message.kind == "end":
                    break
                assert message.observation.dtype == np.uint8 and message.observation.shape == (90, 120)
                received.setdefault(message.trial, []).append(message.observation.copy())
                if message.status != "IN_GAME":
                    assert message.status == "TIMEOUT" and message.result["steps"] == limit
                    continue
                # a fixed, varied action sequence: forward, forward, left, right, back, ...
                action = (message.cycle * 7 + message.trial) % 4
                actions.setdefault(message.trial, []).append(action)
                client.send(message.trial, message.cycle, action)
        assert server.finish(30) == 0, server.output
    finally:
        server.kill()
    assert sorted(received) == list(range(rounds))
    env = gym.make("touchline/RoomFlag-v0", max_frames=limit)
    for trial in range(rounds):
        frame, _ = env.reset(seed=trial_seed(seed, trial))
        expected = [frame.copy()]
        for action in actions[trial]:
            frame, *_ = env.step(action)
            expected.append(frame.copy())
        assert len(received[trial]) == len(expected) == limit + 1
        for cycle, (got, want) in enumerate(zip(received[trial], expected, strict=True)):
            np.testing.assert_array_equal(got, want, err_msg=f"trial {trial} cycle {cycle}")
    assert len({frame.tobytes() for frame in received[0]}) > limit // 2  # the view really changes


def _wait(predicate, timeout=15.0, what="condition"):
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what() if callable(what) else what}"
        time.sleep(0.01)


def test_bad_arena_actions_get_error_replies_and_the_round_goes_on(tmp_path):
    config = write_arena_config(
        tmp_path / "grid.toml", {"task": "Grid", "size": 5, "rounds": 1000, "seed": 1}, serve={"deadline_ms": 600}
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    keys = Keys("touchline", "match")
    session = open_session(endpoint)
    try:
        with Client([endpoint]) as client:
            client.join()
            message = client.receive(timeout=30)
            assert (message.trial, message.cycle, message.status) == (0, 0, "IN_GAME")
            # the client's publisher is matched: its first observation came through the same session
            head = '{"trial": 0, "cycle": 0, "action": '
            cases = [
                ("7", "unknown_action", "out of range"),
                ("-1", "unknown_action", "out of range"),
                ("1.5", "wrong_type", "must be an integer"),
                ("NaN", "not_finite", "NaN"),
                ("1e999", "not_finite", "finite"),
                ('"JUMP"', "unknown_action", "JUMP"),
                ("true", "wrong_type", "bool"),
                ("[0, 50.0, 0.0]", "wrong_type", "list"),
                ("null", "wrong_type", "NoneType"),
            ]
            for sent, (text, _, _) in enumerate(cases, start=1):  # one at a time: each is answered
                client.send_raw((head + text + "}").encode())
                _wait(
                    lambda sent=sent: len([e for e in client.errors if e["error"] != "late"]) >= sent,
                    what=lambda text=text: (
                        f"an error reply to {text}; got {list(client.errors)}, dropped {dict(client.rejected)}, "
                        f"server counts {query_json(session, keys.status)[1]['seats']}"
                    ),
                )
            replies = [e for e in client.errors if e["error"] != "late"]
            for (text, code, words), reply in zip(cases, replies, strict=True):
                assert reply["error"] == code, (text, reply)
                assert words in reply["detail"], (text, reply)
                assert reply["seat"] == 0 and reply["cycle"] == 0
            assert all(
                "valid actions are 0..3" in r["detail"]
                for r in replies
                if r["error"] != "not_finite" or "finite" in r["detail"]
            )
            # nobody acted: the cycle is not played; after the deadline the same frame comes again
            _wait(lambda: client.error_counts["late"] >= 1, what="the late reply")
            late = next(e for e in client.errors if e["error"] == "late")
            assert "not played" in late["detail"]
            again = client.receive(timeout=10)
            assert (again.trial, again.cycle) == (0, 0)
            np.testing.assert_array_equal(again.observation, message.observation)
            # the server is still there and plays a good action (by name, as the join reply lists them)
            client.send_raw((head + '"RIGHT"}').encode())
            following = client.receive(timeout=10)
            while following.cycle == 0:  # cycle 0 again: the action came while the server was sending it again
                client.send_raw((head + '"RIGHT"}').encode())
                following = client.receive(timeout=10)
            assert (following.trial, following.cycle, following.status) == (0, 1, "IN_GAME")
            assert not np.array_equal(following.observation, message.observation)  # now on cell 2
            status = query_json(session, keys.status)[1]
            counted = status["seats"][0]["errors"]
            assert counted["unknown_action"] == 3 and counted["wrong_type"] == 4 and counted["not_finite"] == 2
        server.popen.terminate()
        assert server.finish(20) == 0, server.output
    finally:
        session.close()
        server.kill()


def test_a_local_teacher_seat_and_a_refused_hfo_join(tmp_path):
    """An arena seat played in-process by the server's own teacher; a join that asks for an HFO team
    is refused with a reply naming the arena's team."""
    config = write_arena_config(tmp_path / "grid.toml", {"task": "Grid15", "rounds": 3, "seed": 2}, seat="grid-teacher")
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    try:
        assert server.finish(30) == 0, server.output
    finally:
        server.kill()
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert [(r["outcome"], r["steps"]) for r in served] == in_process_grid(3, 2, size=15)
    config = write_arena_config(tmp_path / "remote.toml", {"task": "Grid", "rounds": 1})
    server = start_server(config, endpoint)
    session = open_session(endpoint)
    try:
        request = {"protocol": PROTOCOL_VERSION, "join_id": "lost-agent-1", "team": "offense", "name": "lost"}
        kind, reply = query_json(session, Keys("touchline", "match").join, json.dumps(request))
        assert kind == "err" and reply["error"] == "wrong_schema" and "'arena'" in reply["detail"]
    finally:
        session.close()
        server.kill()
