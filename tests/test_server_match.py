"""The match server with real agent processes: equality with in-process runs, a client that knows
only docs/PROTOCOL.md, crash and rejoin, joining before the server is up, clean shutdown."""

from __future__ import annotations

import ast
import json
import signal
import subprocess
import sys
import time

import numpy as np
from server_support import ROOT, free_endpoint, open_session, query_json, start_agent, start_server, write_config

import teachers
from sim.actions import ActionType
from sim.hfo import HFOConfig, run_trials
from sim.server import Keys


def test_remote_agents_reproduce_the_in_process_run(tmp_path):
    """Teacher and goalie as separate client processes, 20 seeded trials with noise on: the same
    outcomes and bit-identical trajectories as run_trials in-process."""
    hfo = {"trials": 20, "seed": 11, "frames_per_trial": 300}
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
    offense = start_agent(endpoint, "teachers:Teacher", "offense")
    goalie = start_agent(endpoint, "goalie", "defense", "--role", "goalie")
    try:
        assert server.finish(300) == 0, server.output
        assert offense.finish() == 0 and goalie.finish() == 0, offense.output + goalie.output
    finally:
        for process in (server, offense, goalie):
            process.kill()
    expected = run_trials(
        HFOConfig(**hfo), [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True
    )
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert served == [record.summary() for record in expected]
    assert len({record.outcome for record in expected}) > 1  # a real mix of outcomes, not 20 copies
    with np.load(tmp_path / "trajectories.npz") as saved:
        for record in expected:
            for key, array in record.trajectory.items():
                np.testing.assert_array_equal(saved[f"trial{record.trial}/{key}"], array, err_msg=key)
    assert "late actions: 0" in offense.output and "late actions: 0" in goalie.output


def test_a_client_written_from_the_protocol_page_plays_a_trial(tmp_path):
    script = ROOT / "examples" / "standalone_client.py"
    imported = {
        alias.name.split(".")[0]
        for node in ast.walk(ast.parse(script.read_text()))
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for alias in node.names
    }
    assert imported - set(sys.stdlib_module_names) == {"zenoh"}
    config = write_config(tmp_path / "serve.toml", defense=["goalie"], hfo={"trials": 2, "seed": 3})
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    # run it from an empty directory so that nothing of Touchline can be imported by accident
    client = subprocess.run(
        [sys.executable, "-I", str(script), "--connect", endpoint, "--trials", "0"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    try:
        assert server.finish(180) == 0, server.output
    finally:
        server.kill()
    assert client.returncode == 0, client.stderr
    outcomes = [json.loads(line)["outcome"] for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert len(outcomes) == 2
    for trial, outcome in enumerate(outcomes):
        assert f"trial {trial}: {outcome}" in client.stdout
    assert "match ended: match over" in client.stdout and "errors: 0" in client.stdout


def _watch(session, key, sink):
    return session.declare_subscriber(key, lambda sample: sink.append(json.loads(sample.payload.to_bytes())))


def _wait(predicate, timeout=20.0, what="condition"):
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.01)


def test_sigkilled_client_falls_back_and_rejoins_with_its_token(tmp_path):
    config = write_config(
        tmp_path / "serve.toml",
        defense=["goalie"],
        hfo={"trials": 100000, "seed": 5, "frames_per_trial": 1000},
        serve={"deadline_ms": 5000},
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    keys = Keys("touchline", "match")
    token_file = tmp_path / "seat.token"
    events, monitor = [], []
    session = open_session(endpoint)
    watchers = [_watch(session, keys.events, events), _watch(session, keys.monitor, monitor)]
    agent = rejoined = None
    try:
        agent = start_agent(endpoint, "teacher", "offense", "--token-file", str(token_file))
        agent.wait_for("joined seat 0")
        _wait(lambda: len(monitor) > 20, what="cycles on the monitor")
        killed_at = time.monotonic()
        agent.popen.send_signal(signal.SIGKILL)
        _wait(lambda: any(e["event"] == "left" for e in events), timeout=5, what="the server to notice")
        assert time.monotonic() - killed_at < 1.0
        left = next(e for e in events if e["event"] == "left")
        assert left["seat"] == 0 and left["plays"] == "NOOP"
        # the match carries on without the agent: its seat plays NOOP
        seen = len(monitor)
        _wait(lambda: len(monitor) > seen + 50, what="cycles after the crash")
        after = monitor[seen + 5 : seen + 50]
        assert all(frame["actions"][0][0] == ActionType.NOOP for frame in after)
        rejoined = start_agent(endpoint, "teacher", "offense", "--token-file", str(token_file))
        rejoined.wait_for("rejoined seat 0")
        _wait(lambda: any(e["event"] == "rejoined" and e["seat"] == 0 for e in events), what="the rejoin event")
        seen = len(monitor)
        _wait(
            lambda: any(frame["actions"][0][0] != ActionType.NOOP for frame in monitor[seen:]),
            what="the rejoined agent's actions",
        )
        status = query_json(session, keys.status)[1]
        assert status["seats"][0]["connected"] and status["trials_played"] >= 0
        server.popen.send_signal(signal.SIGTERM)
        assert server.finish(90) == 0, server.output
        assert rejoined.finish(90) == 0
        assert "server shutdown (SIGTERM)" in rejoined.output
        assert any(e["event"] == "match_end" and "SIGTERM" in e["reason"] for e in events)
    finally:
        for watcher in watchers:
            watcher.undeclare()
        session.close()
        for process in (server, agent, rejoined):
            if process is not None:
                process.kill()


def test_a_join_before_the_server_is_up_waits_for_it(tmp_path):
    config = write_config(tmp_path / "serve.toml", defense=["goalie"], hfo={"trials": 1, "seed": 2})
    endpoint = free_endpoint()
    agent = start_agent(endpoint, "teacher", "offense", "--wait", "60")
    server = None
    try:
        # the agent is already retrying when the server starts
        agent.wait_for("waiting for the server")
        server = start_server(config, endpoint)
        assert agent.finish(180) == 0, agent.output
        assert "joined seat 0" in agent.output and "match over; 1 trials here" in agent.output
        assert server.finish(90) == 0
    finally:
        agent.kill()
        if server is not None:
            server.kill()


STOP_IN_A_HANDLER = """
import os, signal, sys, threading, time
import teachers
from sim.hfo import HFOConfig
from sim.server import MatchServer, ServeOptions

server = MatchServer(HFOConfig(trials=1), [None, teachers.make("goalie")], options=ServeOptions(listen=(sys.argv[1],)))
server.open()
signal.signal(signal.SIGUSR2, lambda number, frame: server.stop("signalled"))
with server._acted._cond:  # as the match loop is, inside Event.wait or clear, when a signal comes
    os.kill(os.getpid(), signal.SIGUSR2)
    time.sleep(0.2)  # the handler runs here, in this thread, while the Event's lock is held
assert server._acted.wait(10) and server.seats.changed.wait(10), "stop() did not wake the waits"
assert server.run() == [] and server.stop_reason == "signalled"
server.close()
print("stopped")
"""


def test_stop_from_a_signal_handler_never_deadlocks_the_match_loop():
    """``MatchServer.stop`` is what ``touchline serve``'s SIGTERM and SIGINT handlers call. A handler
    runs in the main thread, maybe while it holds the lock of an Event it waits on: stop takes no
    lock there (setting that Event from the handler hung the server for good), and the waits still
    wake, and run ends at once."""
    done = subprocess.run(
        [sys.executable, "-c", STOP_IN_A_HANDLER, free_endpoint()],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0 and "stopped" in done.stdout, done.stdout + done.stderr
