"""The speed paths of docs/PROTOCOL.md ("Speed") change how a cycle travels, never what is played:
team clients (several seats from one ``touchline play`` process over one zenoh session), each
observation encoding, the queued and the inline hand-off, all give run_trials' trials; a seat asking
for an encoding the server does not speak is refused, naming those it does."""

from __future__ import annotations

import json

import pytest
from server_support import free_endpoint, start_agent, start_server, write_config

import teachers
from agents.client import Client, JoinError, Team
from sim.hfo import HFOConfig, run_trials
from sim.server import MatchServer, ServeOptions


def _served(tmp_path, hfo: dict, agents: list[list[str]], outputs: list | None = None, **layout) -> list[dict]:
    """The trial summaries of a served match whose agents are ``touchline play`` processes (their
    outputs appended to ``outputs``)."""
    config = write_config(tmp_path / "serve.toml", hfo=hfo, serve={"deadline_ms": 30000}, **layout)
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    players = [start_agent(endpoint, *args) for args in agents]
    try:
        assert server.finish(180) == 0, server.output
        for player in players:
            assert player.finish(30) == 0, player.output
            assert "late actions: 0" in player.output, player.output
            if outputs is not None:
                outputs.append(player.output)
    finally:
        for process in (server, *players):
            process.kill()
    return [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]


@pytest.mark.parametrize("bundle", [True, False], ids=["bundled", "seat_by_seat"])
def test_two_team_clients_play_the_in_process_2v2_trials(tmp_path, bundle):
    """Each team one process: ``--policy`` once per seat; the goalie's seat goes to the first policy.
    Bundled (the default: one message a cycle each way per team) or each seat on its own keys."""
    hfo = {"offense": 2, "defense": 2, "trials": 4, "seed": 5, "frames_per_trial": 150}
    extra = [] if bundle else ["--no-bundle"]
    outputs: list[str] = []
    served = _served(
        tmp_path,
        hfo,
        [
            ["teacher", "offense", "--policy", "teacher", *extra],
            ["goalie", "defense", "--policy", "defender", "--role", "goalie", *extra],
        ],
        outputs=outputs,
        offense=["remote", "remote"],
        defense=["remote", "remote"],
    )
    assert all(("in one bundle" in output) == bundle for output in outputs), outputs
    policies = ["teacher", "teacher", "goalie", "defender"]
    expected = run_trials(HFOConfig(**hfo), [teachers.make(name) for name in policies])
    assert served == [record.summary() for record in expected]


def test_queued_agents_and_every_encoding_play_the_in_process_trials(tmp_path):
    """The realtime default (observations handed to the main thread) and the JSON and base64
    encodings play what the defaults (inline, raw f64 bytes) play: the in-process trials."""
    hfo = {"trials": 4, "seed": 12, "frames_per_trial": 200}
    served = _served(
        tmp_path,
        hfo,
        [
            ["teachers:Teacher", "offense", "--queued", "--observation-encoding", "json"],
            ["goalie", "defense", "--role", "goalie", "--queued", "--observation-encoding", "f64-base64"],
        ],
    )
    expected = run_trials(HFOConfig(**hfo), [teachers.make("teacher"), teachers.make("goalie")])
    assert served == [record.summary() for record in expected]


def test_an_unknown_encoding_is_refused_naming_the_known_ones():
    endpoint = free_endpoint()
    with MatchServer(HFOConfig(trials=1), [None, teachers.make("goalie")], options=ServeOptions(listen=(endpoint,))):
        with Client([endpoint], team="offense", observation_encoding="f32", wait_s=20) as client:
            with pytest.raises(JoinError) as refused:
                client.join()
    assert refused.value.code == "wrong_schema"
    assert "'json', 'f64-base64', 'f64'" in str(refused.value)


def test_a_team_needs_one_policy_per_seat():
    with pytest.raises(ValueError, match="at least one seat"):
        Team(team="offense", roles=[])
    team = Team(team="offense", roles=["player", "player"])
    with pytest.raises(ValueError, match="2 seat"):
        team.play([teachers.make("teacher")])
