"""Learned agents in tournaments: a checkpoint trained here (real torch, a few hundred teacher
samples) plays in real worker processes exactly as it plays in-process; learned participants load
the checkpoint the tournament process resolved for them."""

from __future__ import annotations

import sqlite3

import pytest
from tournament_files import GOALIE, write_tournament

import teachers
from agents.hfo.policy import load_policy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from league import tournament as tournament_file
from league.participants import build_policy
from league.runner import run_tournament
from league.store import file_hash
from sim.hfo import HFOConfig, run_trials
from sim.params import ConfigError


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny")
    data = collect(HFOConfig(offense=1, defense=1, seed=5), [teachers.make("teacher"), teachers.make("goalie")], 300)
    cfg = TrainConfig(name="tiny", model="mlp", hidden=(16,), max_epochs=3, batch_size=32, time_limit=20.0)
    result = train(cfg, data, out=folder / "tiny.pt", progress=False)
    assert result.epochs == 3
    return folder / "tiny.pt"


def test_a_trained_checkpoint_plays_its_trials_in_worker_processes(tmp_path, tiny_checkpoint):
    path = write_tournament(
        tmp_path / "t.toml",
        name="learned",
        seed=3,
        trials=6,
        execution={"workers": 2, "batch": 3},
        participants=[{"name": "tiny", "checkpoint": str(tiny_checkpoint), "roles": ["offense"]}, GOALIE],
    )
    summary = run_tournament(tournament_file.load(path), progress=False)
    assert summary.total == 6 and not summary.failed_pairings
    config = HFOConfig(offense=1, defense=1, seed=3)
    expected = [
        run_trials(config, [load_policy(tiny_checkpoint), teachers.make("goalie")], first_trial=k, trials=1)[0]
        for k in range(6)
    ]
    with sqlite3.connect(tmp_path / "t.sqlite") as db:
        rows = db.execute("SELECT outcome, cycles, invalid_actions FROM trials ORDER BY trial").fetchall()
        digest = db.execute("SELECT checkpoint_hash FROM participants WHERE name = 'tiny'").fetchone()[0]
    assert rows == [(r.outcome.name, r.cycles, 0) for r in expected]
    assert digest == file_hash(tiny_checkpoint)


def test_a_learned_participant_loads_the_resolved_checkpoint(tiny_checkpoint):
    seat = {"name": "mlp", "kind": "learned", "source": "mlp", "checkpoint": str(tiny_checkpoint)}
    policy = build_policy(seat)
    reference = load_policy(tiny_checkpoint)
    config = HFOConfig(offense=1, defense=1, seed=8)
    ours = run_trials(config, [policy, teachers.make("goalie")], trials=2)
    theirs = run_trials(config, [reference, teachers.make("goalie")], trials=2)
    assert [(r.outcome, r.cycles) for r in ours] == [(r.outcome, r.cycles) for r in theirs]
    assert policy.name == "mlp"


def test_learned_settings_and_names_are_checked(tmp_path):
    def write(name: str, samples: int = 500):
        return write_tournament(
            tmp_path / "t.toml",
            learned={"cache": "agents-cache", "samples": samples},
            participants=[{"name": "a", "learned": name, "roles": ["offense"]}, GOALIE],
        )

    path = write("lstm")
    loaded = tournament_file.load(path)
    settings = loaded.learned_settings()
    assert (settings.cache, settings.samples) == (str(tmp_path / "agents-cache"), 500)
    assert loaded.fingerprint()["learned"] == {"samples": 500, "seed": 101}
    write("gpt")
    with pytest.raises(ConfigError, match="unknown learned agent 'gpt'"):
        tournament_file.load(path)
    write("mlp", samples=5)
    with pytest.raises(ConfigError, match=r"\[learned\] samples: must be >= 100"):
        tournament_file.load(path)
