"""The CLI fails loudly and in one line: no overwritten checkpoint or demonstrations without
``--force``, no silent fresh start on ``--resume``, and a one-line error (never a traceback) for a
damaged store, a non-UTF-8 TOML file, a closed output pipe and out-of-range numbers. The cases run
``touchline`` as a process on real files; the parser's and the TOML loader's run ``league.cli.main``
in this process (the same code, without a process start per case)."""

from __future__ import annotations

import sqlite3
import subprocess
import sys

import pytest
from tournament_files import write_tournament

from league import tournament as tournament_file
from league.cli import main
from league.runner import run_tournament
from league.store import Store

TOUCHLINE = [sys.executable, "-m", "league.cli"]


def touchline(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([*TOUCHLINE, *args], capture_output=True, text=True, timeout=timeout)


def in_process(capsys, *args: str) -> subprocess.CompletedProcess:
    """``touchline ARGS`` through ``league.cli.main`` in this process, as a completed process."""
    try:
        code = main(list(args))
    except SystemExit as exit:  # argparse's errors
        code = exit.code
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, captured.out, captured.err)


def one_line_error(result: subprocess.CompletedProcess, *needles: str) -> None:
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip() and not line.startswith((" ", "usage"))]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_train_refuses_to_overwrite_a_checkpoint_before_any_work(tmp_path, capsys):
    checkpoint = tmp_path / "model.pt"
    checkpoint.write_bytes(b"a checkpoint")
    config = tmp_path / "train.toml"
    # the demonstrations do not exist: the refusal must come before they are read
    config.write_text(f'[train]\nname = "m"\ndata = "{tmp_path / "missing"}"\nout = "{checkpoint}"\n')
    one_line_error(touchline("train", "--config", str(config)), str(checkpoint), "--force", "--resume")
    assert checkpoint.read_bytes() == b"a checkpoint"
    forced = in_process(capsys, "train", "--config", str(config), "--force")
    assert forced.returncode == 2 and "--force" not in forced.stderr and "missing" in forced.stderr


def test_record_refuses_to_overwrite_demonstrations(tmp_path, capsys):
    out = tmp_path / "demos"
    out.mkdir()
    (out / "meta.json").write_text('{"samples": 5}\n')
    one_line_error(in_process(capsys, "record", "--samples", "20", "--out", str(out)), str(out), "--force")
    assert [path.name for path in out.iterdir()] == ["meta.json"]
    forced = touchline("record", "--samples", "20", "--out", str(out), "--force")
    assert forced.returncode == 0, forced.stderr
    assert '"samples": 20' in (out / "meta.json").read_text() and (out / "arrays.npz").exists()
    (tmp_path / "empty").mkdir()  # an empty folder holds nothing to lose
    assert in_process(capsys, "record", "--samples", "20", "--out", str(tmp_path / "empty")).returncode == 0


@pytest.fixture
def small(tmp_path):
    return write_tournament(tmp_path / "t.toml", trials=2, store="t.sqlite", execution={"workers": 1, "batch": 2})


def test_resume_says_when_there_is_nothing_to_resume(small, tmp_path):
    store = tmp_path / "t.sqlite"
    one_line_error(touchline("tournament", str(small), "--resume", "--no-report"), str(store), "does not exist")
    assert not store.exists()
    store.touch()
    one_line_error(touchline("tournament", str(small), "--resume", "--no-report"), str(store), "is empty")
    store.unlink()
    # a run that stopped before its first batch: the store holds the tournament and no trial
    tournament = tournament_file.load(small)
    with Store(store, create=True) as opened:
        opened.create_tournament(tournament, {}, "t.sqlite-logs")
    resumed = touchline("tournament", str(small), "--resume", "--no-report", "--no-progress")
    assert resumed.returncode == 0, resumed.stderr
    assert "no trial yet: starting from its first trial" in resumed.stderr and "2 trials played" in resumed.stderr


def _damage_the_trials_table(store) -> None:
    with sqlite3.connect(store) as db:
        page_size = db.execute("PRAGMA page_size").fetchone()[0]
        root = db.execute("SELECT rootpage FROM sqlite_master WHERE name = 'trials'").fetchone()[0]
    with open(store, "r+b") as handle:
        handle.seek((root - 1) * page_size)
        handle.write(b"\xa5" * page_size)


def test_a_damaged_store_is_a_one_line_error(small, tmp_path):
    run_tournament(tournament_file.load(small), progress=False)
    store = tmp_path / "t.sqlite"
    assert not (tmp_path / "t.sqlite-wal").exists()  # everything is in the file being damaged
    _damage_the_trials_table(store)
    one_line_error(touchline("report", str(store)), str(store), "damaged", "malformed")
    one_line_error(touchline("tournament", str(small), "--resume", "--no-report"), str(store), "damaged")


@pytest.mark.parametrize("command", ["hfo", "serve", "tournament", "train"])
def test_a_toml_file_that_is_not_utf8_is_a_one_line_error(command, tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes("[hfo]\ntrials = 2\n# équipe\n".encode("latin-1"))
    args = [str(path)] if command == "tournament" else ["--config", str(path)]
    one_line_error(in_process(capsys, command, *args), str(path), "not UTF-8")


def test_a_closed_output_pipe_ends_quietly():
    process = subprocess.Popen(
        [*TOUCHLINE, "hfo", "--trials", "2", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    process.stdout.close()  # as `| head` does once it has its lines
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 141 and b"Traceback" not in stderr and b"Error" not in stderr


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["hfo", "--seed", "-1"], "argument --seed: must be 0.."),
        (["tournament", "t.toml", "--workers", "-1"], "argument --workers: must be >= 0, got -1"),
        (["hfo", "--trials", "1e20"], "argument --trials: a whole number is needed, got '1e20'"),
        (["hfo", "--trials", str(10**20)], "argument --trials: must be 1..1000000000"),
        (["evaluate", "--trials", "0"], "argument --trials: must be 1.."),
    ],
)
def test_out_of_range_numbers_are_refused_by_the_parser(args, needle, capsys):
    one_line_error(in_process(capsys, *args), needle)


def test_version():
    from importlib import metadata

    result = touchline("--version", timeout=60)
    assert result.returncode == 0 and result.stdout.strip() == f"touchline {metadata.version('touchline')}"


def test_play_team_names_a_missing_or_broken_checkpoint(tmp_path, capsys):
    """``touchline play-team --team X.pt`` loads a learned team (league.season.make_team): a missing
    or broken checkpoint is a one-line error naming it, before any connection is tried."""
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    for path, needle in ((tmp_path / "missing.pt", "no such team checkpoint"), (broken, "not a team checkpoint")):
        assert main(["play-team", "--team", str(path), "--side", "left", "--wait", "0.1"]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and needle in err, err
    assert main(["play-team", "--team", "nobody", "--side", "left", "--wait", "0.1"]) == 2
    assert ".pt checkpoint" in capsys.readouterr().err
