"""``touchline play`` as a supervisor's child and a careful seat holder, with real processes: a policy
that cannot play its seat never takes it; a seat whose agent never acted is free again and its
trials are marked agentless; a lost server is exit code 3; a refused key is dropped; ``--reconnect``
waits for the server to come back; errors name no zenoh source file."""

from __future__ import annotations

import json
import signal
import time

import torch
from server_support import free_endpoint, open_session, query_json, start_agent, start_server, write_config

import teachers
from agents.client import Client
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from sim.hfo import HFOConfig
from sim.server import Keys

KEYS = Keys("touchline", "match")


def test_a_misfit_policy_never_takes_the_seat_and_an_agent_that_never_acts_frees_it(tmp_path):
    torch.set_num_threads(1)
    data = collect(HFOConfig(seed=4), [teachers.make("teacher"), teachers.make("goalie")], 400, slots=1)
    checkpoint = tmp_path / "one_v_one.pt"
    train(TrainConfig(name="mlp", max_epochs=1), data, out=checkpoint, progress=False)
    # 1v2: the offense observes 77 features, the checkpoint was trained on 68
    config = write_config(
        tmp_path / "serve.toml",
        defense=["goalie", "remote"],
        hfo={"trials": 100000, "seed": 6, "frames_per_trial": 60},
        serve={"deadline_ms": 300},
    )
    endpoint = free_endpoint()
    results = tmp_path / "results.jsonl"
    server = start_server(config, endpoint, "--results", str(results))
    session = open_session(endpoint)
    events = []
    watcher = session.declare_subscriber(
        KEYS.events, lambda sample: events.append(json.loads(sample.payload.to_bytes()))
    )
    defender = None
    try:
        misfit = start_agent(endpoint, str(checkpoint), "offense")
        assert misfit.finish(60) == 2, misfit.output
        assert "cannot play seat 0" in misfit.output and "77" in misfit.output
        seats = query_json(session, KEYS.status)[1]["seats"]
        assert not seats[0]["taken"] and not seats[0]["connected"]  # it never held the seat
        # a client that lets the match start and leaves without ever acting: the seat is free again
        defender = start_agent(endpoint, "teacher", "defense")
        with Client([endpoint], team="offense", name="silent") as silent:
            silent.join()
            assert silent.receive(timeout=60).kind == "obs"
        _wait(lambda: any(e["event"] == "left" and e["seat"] == 0 for e in events), "the silent client's exit")
        left = next(i for i, e in enumerate(events) if e["event"] == "left")
        assert events[left]["freed"]
        _wait(lambda: any(e["event"] == "trial_end" for e in events[left:]), "a trial without an agent on seat 0")
        with Client([endpoint], team="offense", name="teacher") as client:
            assert client.join().index == 0 and not client.seat.reply["rejoined"]
            played: list[dict] = []  # taken as each trial ends; play keeps none (a long run's memory)
            assert client.play(teachers.make("teacher"), trials=2, timeout=30, on_result=played.append) == []
        assert len(played) == 2
        server.popen.send_signal(signal.SIGTERM)
        assert server.finish(30) == 0, server.output
    finally:
        watcher.undeclare()
        session.close()
        for process in (server, defender):
            if process is not None:
                process.kill()
    lines = {line["trial"]: line for line in map(json.loads, results.read_text().splitlines())}
    before = [line for trial, line in lines.items() if trial < played[0]["trial"]]
    assert before and all(line["agentless_seats"] == [0] for line in before)  # the silent client's, and after
    assert all("agentless_seats" not in lines[result["trial"]] for result in played)  # the teacher's
    assert "agentless trials: " in server.output and "seats 0" in server.output


def _wait(predicate, what: str, timeout: float = 30.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.01)


def test_exit_codes_a_refused_key_and_waiting_for_the_server_to_come_back(tmp_path):
    endpoint = free_endpoint()
    endless = write_config(tmp_path / "endless.toml", hfo={"trials": 100000, "seed": 1}, serve={"deadline_ms": 5000})
    short = write_config(tmp_path / "short.toml", hfo={"trials": 2, "seed": 2})
    keep, lose = tmp_path / "offense.key", tmp_path / "defense.key"
    first = start_server(endless, endpoint)
    patient = start_agent(endpoint, "teacher", "offense", "--token-file", str(keep), "--reconnect", "--wait", "60")
    plain = start_agent(endpoint, "goalie", "defense", "--token-file", str(lose))
    second = goalie = None
    try:
        patient.wait_for("joined seat 0")
        plain.wait_for("joined seat 1")
        old_key = json.loads(keep.read_text())["key"]
        assert oct(keep.stat().st_mode & 0o777) == "0o600"
        first.popen.send_signal(signal.SIGKILL)  # the server dies without a word
        assert plain.finish(30) == 3, plain.output
        assert "server down" in plain.output
        patient.wait_for("waiting up to 60 s for the server to come back")
        second = start_server(short, endpoint)
        # a restarted agent with the dead server's key: refused, dropped, joined afresh
        goalie = start_agent(endpoint, "goalie", "defense", "--token-file", str(lose))
        assert goalie.finish(60) == 0, goalie.output
        assert "refused the saved seat key" in goalie.output and "joined seat 1" in goalie.output
        assert patient.finish(60) == 0, patient.output
        assert patient.output.count("joined seat 0") == 2 and "match over; 2 trials here" in patient.output
        assert json.loads(keep.read_text())["key"] != old_key
        assert second.finish(30) == 0
    finally:
        for process in (first, second, patient, plain, goalie):
            if process is not None:
                process.kill()


def test_no_server_is_exit_code_1_with_no_zenoh_source_path(tmp_path):
    agent = start_agent(free_endpoint(), "teacher", "offense", "--wait", "0.5")
    assert agent.finish(30) == 1
    assert "no zenoh endpoint answered" in agent.output
    assert ".rs:" not in agent.output and ".cargo" not in agent.output, agent.output
