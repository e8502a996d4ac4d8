"""Learned policies as network agents: an LSTM checkpoint joins a real server process and plays
the same trials it plays in-process; a server seat can be recorded as demonstrations."""

from __future__ import annotations

import json

import numpy as np
import torch
from server_support import free_endpoint, start_server, write_config

import teachers
from agents.client import Client
from agents.hfo.policy import load_policy
from agents.hfo.remote import record_seat
from agents.hfo.rollout import collect, play
from agents.hfo.train import TrainConfig, train
from sim.hfo import HFOConfig

torch.set_num_threads(1)


def test_an_lstm_checkpoint_plays_over_the_network_as_in_process(tmp_path):
    data = collect(HFOConfig(seed=2), [teachers.make("teacher"), teachers.make("goalie")], 400, slots=4)
    cfg = TrainConfig(name="lstm", model="lstm", sequences="episodic", batch_size=4, max_epochs=3, hidden=(24, 12))
    train(cfg, data, out=tmp_path / "lstm.pt", progress=False)
    hfo = {"trials": 6, "seed": 17, "frames_per_trial": 200}
    config = write_config(tmp_path / "serve.toml", defense=("goalie",), hfo=hfo, serve={"deadline_ms": 30000})
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    try:
        with Client(connect=[endpoint], team="offense") as client:
            client.play(load_policy(tmp_path / "lstm.pt"))
        assert server.finish(120) == 0, server.output
    finally:
        server.kill()
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    local = play(HFOConfig(**hfo), [load_policy(tmp_path / "lstm.pt"), teachers.make("goalie")], slots=3).records
    assert [(r["trial"], r["outcome"], r["cycles"]) for r in served] == [
        (r.trial, r.outcome.name, r.cycles) for r in local
    ]


def test_recording_a_server_seat_equals_recording_in_process(tmp_path):
    hfo = {"trials": 10, "seed": 4}
    config = write_config(tmp_path / "serve.toml", defense=("goalie",), hfo=hfo, serve={"deadline_ms": 30000})
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    try:
        remote = record_seat(teachers.make("teacher"), 300, connect=[endpoint])
        assert server.finish(120) == 0, server.output
    finally:
        server.kill()
    local = collect(HFOConfig(seed=4), [teachers.make("teacher"), teachers.make("goalie")], 300)
    assert len(remote) == 300
    assert np.allclose(remote.observations, local.observations)
    assert np.array_equal(remote.actions, local.actions)
    assert np.array_equal(remote.outcomes, local.outcomes) and np.array_equal(remote.seeds, local.seeds)
