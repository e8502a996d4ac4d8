"""HFO's high- and mid-level action sets over the network: a seat that joins with
``"action_set": "high"`` sends its policy's high-level decisions, the server plays each from the
seat's own view exactly as in-process, and bad high- or mid-level actions get error replies that
name the problem."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from server_support import free_endpoint, open_session, start_agent, start_server, write_config

import teachers
from agents.client import Client, JoinError
from sim.hfo import HFOConfig, run_trials
from sim.server import Keys, MatchServer, ServeOptions
from teachers.highlevel import ScriptedHighLevel

KEYS = Keys("touchline", "match")


@pytest.mark.parametrize("action_set", ["auto", "low"])
def test_a_networked_high_level_trial_ends_as_in_process(tmp_path, action_set):
    """``touchline play --policy teachers.highlevel:ScriptedHighLevel`` (which joins with the high-level set;
    with ``--action-set low`` its decisions are expanded on the agent's side) and the goalie as separate
    processes: the same outcomes and bit-identical trajectories as run_trials with the policy in-process."""
    hfo = {"trials": 8, "seed": 2, "frames_per_trial": 300}
    config = write_config(tmp_path / "serve.toml", hfo=hfo, serve={"deadline_ms": 30000})
    endpoint = free_endpoint()
    server = start_server(
        config,
        endpoint,
        "--results",
        str(tmp_path / "results.jsonl"),
        "--trajectories",
        str(tmp_path / "trajectories.npz"),
    )
    session = open_session(endpoint)
    events = []
    watcher = session.declare_subscriber(KEYS.events, lambda s: events.append(json.loads(s.payload.to_bytes())))
    offense = start_agent(endpoint, "teachers.highlevel:ScriptedHighLevel", "offense", "--action-set", action_set)
    goalie = start_agent(endpoint, "goalie", "defense", "--role", "goalie")
    try:
        assert server.finish(180) == 0, server.output
        assert offense.finish() == 0 and goalie.finish() == 0, offense.output + goalie.output
    finally:
        watcher.undeclare()
        session.close()
        for process in (server, offense, goalie):
            process.kill()
    joined = {event["seat"]: event for event in events if event["event"] == "joined"}
    assert joined[0]["action_set"] == ("high" if action_set == "auto" else "low") and joined[1]["action_set"] == "low"
    expected = run_trials(HFOConfig(**hfo), [ScriptedHighLevel(), teachers.make("goalie")], record_trajectories=True)
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert served == [record.summary() for record in expected]
    assert len({record.outcome for record in expected}) > 1  # a mix of outcomes, not 8 copies of one
    with np.load(tmp_path / "trajectories.npz") as saved:
        for record in expected:
            for key, array in record.trajectory.items():
                np.testing.assert_array_equal(saved[f"trial{record.trial}/{key}"], array, err_msg=key)
    assert "late actions: 0" in offense.output


class Refusals:
    """A served 1v1 with a local goalie and seat 0 joined in ``action_set`` by this process; every
    message is for the cycle being played, so only the action itself can be wrong."""

    def __init__(self, action_set: str):
        self.endpoint = free_endpoint()
        options = ServeOptions(listen=(self.endpoint,), deadline_ms=60_000)
        self.server = MatchServer(HFOConfig(trials=1, seed=3), [None, teachers.make("goalie")], options=options)
        self.server.open()
        self.runner = threading.Thread(target=self.server.run, daemon=True)
        self.client = Client([self.endpoint], team="offense", action_set=action_set)
        self.seat = self.client.join()
        self.runner.start()
        self.first = self.client.receive(timeout=60)
        assert self.first.kind == "obs"

    def refused(self, action) -> dict:
        """The error reply to one action message carrying ``action`` (a ``str``: its JSON text)."""
        count = len(self.client.errors)
        text = action if isinstance(action, str) else json.dumps(action)
        self.client.send_raw(f'{{"trial": {self.first.trial}, "cycle": {self.first.cycle}, "action": {text}}}'.encode())
        end = time.monotonic() + 20
        while len(self.client.errors) == count:
            assert time.monotonic() < end, f"no error reply to {action!r}"
            time.sleep(0.005)
        return self.client.errors[-1]

    def close(self) -> None:
        self.server.stop("test over")
        self.runner.join(30)
        self.client.close()
        self.server.close()


@pytest.fixture(scope="module")
def high():  # one match for every case: refused messages leave its first cycle open
    match = Refusals("high")
    yield match
    match.close()


def test_the_join_reply_describes_the_high_level_set(high):
    reply = high.seat.reply
    assert high.seat.action_set == reply["action_set"] == "high"
    assert reply["actions"] == {"MOVE": 8, "SHOOT": 9, "PASS": 10, "DRIBBLE": 11, "NOOP": 13}
    assert reply["parameters"]["PASS"] == ["unum"] and reply["parameters"]["SHOOT"] == []
    assert reply["unums"] == {"PASS": []}  # no teammate in a 1v1


@pytest.mark.parametrize(
    ("action", "code", "named"),
    [
        ('"KICK"', "unknown_action", "KICK"),  # a low-level name in the high-level set
        (3, "unknown_action", "MOVE 8"),  # a low-level number: the detail lists the seat's set
        ([15], "unknown_action", "REDUCE_ANGLE_TO_GOAL"),  # a defense action for the offense
        (["PASS", 2], "unknown_action", "no teammate"),  # nobody wears 2 in a 1v1 offense
        (["PASS"], "wrong_schema", "one argument"),
        (["SHOOT", 1], "wrong_schema", "no argument"),
        ([9.0], "wrong_type", "integer"),
        ([], "wrong_type", "high-level action"),
        ({"type": "SHOOT"}, "wrong_type", "high-level action"),
    ],
)
def test_bad_high_level_actions_get_a_clear_error(high, action, code, named):
    error = high.refused(action)
    assert error["error"] == code and named in error["detail"], error


def test_bad_mid_level_actions_get_a_clear_error():
    match = Refusals("mid")
    try:
        assert match.seat.reply["actions"]["KICK_TO"] == 4
        assert match.seat.reply["parameters"]["KICK_TO"] == ["x", "y", "speed"]
        for action, code, named in (
            (["KICK_TO", 0.5, 0.0], "wrong_schema", "x, y, speed"),
            (["MOVE_TO", 0.5, "up"], "wrong_type", "y"),
            ('["MOVE_TO", 0.5, 1e999]', "not_finite", "y must be finite"),
            (["SHOOT"], "unknown_action", "KICK_TO 4"),
            (["INTERCEPT", 1], "wrong_schema", "no parameters"),
        ):
            error = match.refused(action)
            assert error["error"] == code and named in error["detail"], (action, error)
    finally:
        match.close()


def test_an_action_set_the_session_does_not_offer_is_refused_at_the_join():
    endpoint = free_endpoint()
    options = ServeOptions(listen=(endpoint,))
    with MatchServer(HFOConfig(trials=1), [None, teachers.make("goalie")], options=options):
        with Client([endpoint], team="offense", action_set="telepathy", wait_s=30) as client:
            with pytest.raises(JoinError) as refused:
                client.join()
    assert refused.value.code == "wrong_schema"
    assert "'low', 'high', 'mid'" in str(refused.value) and "telepathy" in str(refused.value)
