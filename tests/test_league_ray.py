"""The Ray backend against a local Ray instance started by the run (optional extra: skipped without ray)."""

from __future__ import annotations

import sqlite3

import pytest
from tournament_files import write_tournament

from league import tournament as tournament_file
from league.runner import run_tournament

ray = pytest.importorskip("ray")


def test_ray_backend_plays_the_same_trials_as_the_process_pool(tmp_path):
    rows = {}
    for backend in ("ray", "process"):
        path = write_tournament(
            tmp_path / f"{backend}.toml",
            name="fan",
            seed=9,
            trials=6,
            store=f"{backend}.sqlite",
            tournament={"match_logs": False},
            execution={"backend": backend, "workers": 1, "batch": 3},
        )
        summary = run_tournament(tournament_file.load(path), progress=False)
        assert summary.total == 6
        with sqlite3.connect(tmp_path / f"{backend}.sqlite") as db:
            rows[backend] = db.execute("SELECT trial, seed, outcome, cycles FROM trials ORDER BY trial").fetchall()
    assert rows["ray"] == rows["process"]
    assert not ray.is_initialized()
