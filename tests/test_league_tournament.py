"""Tournaments end to end: real SQLite stores, real worker processes, a real SIGKILL, a real remote agent."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from tournament_files import GOALIE, TEACHER, policy, write_tournament

import teachers
from league import tournament as tournament_file
from league.runner import run_tournament
from sim.hfo import HFOConfig, run_trials
from sim.params import ConfigError

TOUCHLINE = [sys.executable, "-m", "league.cli"]


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


BASIC = [TEACHER, policy("random", "offense"), GOALIE]


def basic(path: Path, trials: int, workers: int, batch: int, extra: list[dict] = ()) -> Path:
    """teacher and random against the goalie, seed 11."""
    return write_tournament(
        path, trials=trials, participants=[*BASIC, *extra], execution={"workers": workers, "batch": batch}
    )


def expected(offense: str, trials: int, seed: int = 11) -> list[tuple[str, int]]:
    config = HFOConfig(offense=1, defense=1, trials=trials, seed=seed)
    # each trial alone, as the league plays it (a fresh game per trial)
    records = [
        run_trials(config, [teachers.make(offense), teachers.make("goalie")], first_trial=k, trials=1)[0]
        for k in range(trials)
    ]
    return [(r.outcome.name, r.cycles) for r in records]


def stored(store: Path, offense: str) -> list[tuple[str, int]]:
    with sqlite3.connect(store) as db:
        return db.execute(
            "SELECT outcome, cycles FROM trials t JOIN pairings p ON p.id = t.pairing_id "
            "WHERE p.offense = ? ORDER BY trial",
            (offense,),
        ).fetchall()


def test_tournament_matches_run_trials_and_resume_is_a_no_op(tmp_path):
    path = basic(tmp_path / "t.toml", trials=8, workers=2, batch=3)
    # the report at the end is tested with the replays (test_single_trial_reference_and_report)
    result = subprocess.run(
        [*TOUCHLINE, "tournament", str(path), "--no-progress", "--no-report"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "16 trials played" in result.stderr and "16 stored" in result.stderr
    for offense in ("teacher", "random"):
        assert stored(tmp_path / "t.sqlite", offense) == expected(offense, 8)
    # a second run without --resume is refused; with --resume there is nothing left to play
    again = subprocess.run([*TOUCHLINE, "tournament", str(path)], capture_output=True, text=True, timeout=60)
    assert again.returncode == 2 and "--resume" in again.stderr
    summary = run_tournament(tournament_file.load(path), resume=True, progress=False)
    assert summary.played == 0 and summary.total == 16


def test_sigkill_then_resume_loses_and_repeats_nothing(tmp_path):
    trials = 30
    path = basic(tmp_path / "t.toml", trials=trials, workers=1, batch=2)
    store = tmp_path / "t.sqlite"
    process = subprocess.Popen(
        [*TOUCHLINE, "tournament", str(path), "--no-progress", "--no-report"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    # readiness signal: committed trials appear in the store
    deadline = time.monotonic() + 90
    count = 0
    while count < 6 and time.monotonic() < deadline and process.poll() is None:
        if store.exists():
            try:
                with sqlite3.connect(store, timeout=5) as db:
                    count = db.execute("SELECT count(*) FROM trials").fetchone()[0]
            except sqlite3.OperationalError:
                count = 0
    assert process.poll() is None, "the run finished before it could be killed: make it longer"
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    with sqlite3.connect(store) as db:
        partial = db.execute("SELECT count(*) FROM trials").fetchone()[0]
    assert 6 <= partial < 2 * trials
    summary = run_tournament(tournament_file.load(path), resume=True, progress=False)
    assert summary.total == 2 * trials and summary.played == 2 * trials - partial
    for offense in ("teacher", "random"):
        assert stored(store, offense) == expected(offense, trials)
    with sqlite3.connect(store) as db:
        assert db.execute("SELECT count(DISTINCT status) FROM pairings").fetchone()[0] == 1
        assert db.execute("SELECT status FROM pairings").fetchone()[0] == "DONE"


def test_failing_participants_are_recorded_and_the_tournament_goes_on(tmp_path, monkeypatch):
    (tmp_path / "brittle.py").write_text(
        textwrap.dedent("""
        from sim.policy import Policy

        class Broken(Policy):
            def __init__(self):
                raise RuntimeError("no weights here")

            def act(self, observation):
                return None

        class Flaky(Policy):
            def act(self, observation):
                raise ValueError("bad day")
    """)
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    extra = [policy("broken", "offense", source="brittle:Broken"), policy("flaky", "offense", source="brittle:Flaky")]
    path = basic(tmp_path / "t.toml", trials=4, workers=2, batch=2, extra=extra)
    summary = run_tournament(tournament_file.load(path), progress=False)
    assert summary.failed_pairings == ["broken v goalie"]
    with sqlite3.connect(tmp_path / "t.sqlite") as db:
        statuses = dict(db.execute("SELECT offense, status FROM pairings"))
        assert statuses == {"teacher": "DONE", "random": "DONE", "broken": "ERROR", "flaky": "DONE"}
        rows = db.execute("SELECT participant, status, detail FROM agent_statuses ORDER BY id").fetchall()
    assert ("broken", "ERROR") in {(p, s) for p, s, _ in rows}
    assert any("no weights here" in d for p, _, d in rows if p == "broken")
    assert sum(1 for p, s, _ in rows if p == "flaky" and s == "INVALID") == 4  # one per trial


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_remote_participant_in_another_process_and_one_that_never_joins(tmp_path):
    port = _free_port()
    path = write_tournament(
        tmp_path / "t.toml",
        name="net",
        trials=5,
        remote={"server": "league-test", "listen": [f"tcp/127.0.0.1:{port}"]},
        execution={"workers": 1},
        participants=[
            TEACHER,
            {"name": "visitor", "remote": True, "join_timeout": 60, "action_timeout": 5, "roles": ["offense"]},
            {"name": "ghost", "remote": True, "join_timeout": 0.5, "roles": ["offense"]},
            GOALIE,
        ],
    )
    agent = subprocess.Popen(
        [
            *TOUCHLINE,
            "play",
            "--policy",
            "teacher",
            "--server",
            "league-test",
            "--match",
            "visitor",
            "--connect",
            f"tcp/127.0.0.1:{port}",
            "--wait",
            "60",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        summary = run_tournament(tournament_file.load(path), progress=False)
        output, _ = agent.communicate(timeout=30)
    finally:
        if agent.poll() is None:
            agent.kill()
    assert agent.returncode == 0, output
    assert summary.failed_pairings == ["ghost v goalie"]
    store = tmp_path / "t.sqlite"
    with sqlite3.connect(store) as db:
        rows = db.execute("SELECT participant, status, trial FROM agent_statuses").fetchall()
    assert ("ghost", "TIMEOUT", None) in rows
    # the seat counts as connected only once the agent's liveliness token appears (after its
    # subscribers), so no first observation is lost: every trial over the network is exactly the
    # trial the same policy plays in-process, and no cycle was missed
    assert rows == [("ghost", "TIMEOUT", None)]
    assert stored(store, "visitor") == stored(store, "teacher") == expected("teacher", 5)


@pytest.mark.parametrize(
    "body, message",
    [
        ("", "missing the [tournament] table"),
        ('[tournament]\nname = "x"\ntrials = 0\n', "trials: must be >= 1"),
        (
            '[tournament]\nname = "x"\n[[participant]]\nname = "a"\npolicy = "nonsense"\nroles = ["offense"]\n',
            "unknown policy 'nonsense'",
        ),
        (
            '[tournament]\nname = "x"\n[[participant]]\nname = "a"\npolicy = "teacher"\nroles = ["striker"]\n',
            "roles must be a non-empty list",
        ),
        (
            '[tournament]\nname = "x"\n[[participant]]\nname = "a"\npolicy = "teacher"\n'
            'remote = true\nroles = ["offense"]\n',
            "exactly one of",
        ),
        (
            '[tournament]\nname = "x"\n[[participant]]\nname = "a"\ncheckpoint = "missing.pt"\nroles = ["offense"]\n',
            "does not exist",
        ),
        (
            '[tournament]\nname = "x"\n[[participant]]\nname = "a"\npolicy = "teacher"\nroles = ["offense"]\n',
            "needs at least one defense participant",
        ),
        (
            '[tournament]\nname = "x"\n[hfo]\noffense = 0\n[[participant]]\nname = "a"\npolicy = "teacher"\n'
            'roles = ["offense"]\n',
            "offense must be 1..11",
        ),
        ('[tournament]\nname = "x"\ncolour = "red"\n', "unknown key(s) colour"),
        (
            '[tournament]\nname = "x"\n[execution]\nbackend = "slurm"\n'
            '[[participant]]\nname = "a"\npolicy = "teacher"\n'
            'roles = ["offense", "defense"]\n',
            "backend: must be one of process, ray",
        ),
        ('[tournament\nname = "x"\n', "not valid TOML"),
    ],
)
def test_bad_tournament_files_name_the_problem(tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(ConfigError) as error:
        tournament_file.load(path)
    assert message in str(error.value)
    assert str(path) in str(error.value)


def test_bad_file_on_the_command_line_exits_2_with_the_message(tmp_path):
    path = write(tmp_path / "bad.toml", '[tournament]\nname = "x"\ntrials = -3\n')
    result = subprocess.run([*TOUCHLINE, "tournament", str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "trials: must be >= 1" in result.stderr
