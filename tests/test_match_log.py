"""Full-match logs (``sim.match_log``): a match played by two formation teams is recorded (every
command and move, the states, the calls), saved, read back and re-simulated on a fresh ``Match``
bit for bit; the logged match is the one ``play_match`` plays; a damaged or mismatched file is
refused with its problem named; ``touchline match`` plays and logs one as a process."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import teachers
from league.cli import main
from sim import match_log, matchlog
from sim.actions import ActionType
from sim.hfo import HFOConfig
from sim.match import Match, MatchRules, PlayMode
from sim.match_game import play_match
from sim.params import ConfigError, ServerParams
from teachers.teams import make_team

TOUCHLINE = [sys.executable, "-m", "league.cli"]
#: a short match with goals, a goalie's catch and its free kick (seed 29), no extra time
RULES = MatchRules(half_time=250, nr_extra_halfs=0)
SEED = 29


@pytest.fixture(scope="module")
def played():
    return match_log.play_logged_match(make_team("formation"), make_team("formation-weak"), rules=RULES, seed=SEED)


@pytest.fixture(scope="module")
def saved(played, tmp_path_factory):
    return match_log.write(tmp_path_factory.mktemp("match") / "match.npz", played[1])


def test_the_logged_match_is_the_one_play_match_plays(played):
    record, log = played
    reference = play_match(make_team("formation"), make_team("formation-weak"), rules=RULES, seed=SEED)
    assert (record.score, record.cycles, record.invalid) == (reference.score, reference.cycles, reference.invalid)
    assert [(c.time, c.stoppage, c.mode, c.ball) for c in record.calls] == [
        (c.time, c.stoppage, c.mode, c.ball) for c in reference.calls
    ]
    assert log.teams == ("formation", "formation-weak") and log.score == record.score and log.cycles == record.cycles
    assert [call[3] for call in log.header["calls"]] == [c.mode.log_name for c in record.calls]


def test_a_saved_match_re_simulates_bit_for_bit(played, saved):
    _, log = played
    back = match_log.read(saved)
    assert match_log.compare(log, back) == []  # the file holds what was recorded
    assert back.header["rules"]["half_time"] == RULES.half_time and back.header["seed"] == SEED
    n, rows = 22, back.cycles + 1
    assert back.arrays["commands"].shape == (back.cycles, n, 3) and back.arrays["players"].shape == (rows, n, 4)
    # the match had a goal, a catch, kick-offs moved into place: the replay covers them
    modes = {PlayMode(int(m)) for m in back.arrays["mode"]}
    assert {PlayMode.BEFORE_KICK_OFF, PlayMode.KICK_OFF_L, PlayMode.AFTER_GOAL_L, PlayMode.TIME_OVER} <= modes
    assert back.score == (2, 0) and back.arrays["score"][-1].tolist() == [2, 0]
    assert any(text.startswith("goalie_catch_ball") for _, _, text in back.header["messages"])
    assert len(back.arrays["moves"]) > 22
    assert match_log.check(back) == []
    # a changed command makes a different match: the check is not vacuous
    bent = match_log.FullMatchLog(back.header, {**back.arrays, "commands": back.arrays["commands"].copy()})
    first_play = int(np.flatnonzero(back.arrays["mode"] == PlayMode.PLAY_ON)[0])
    bent.arrays["commands"][first_play, 9] = (ActionType.DASH, 100.0, 90.0)
    problems = match_log.check(bent)
    assert "state digest differs" in problems and any(p.startswith("players differs from row") for p in problems)


def test_a_bare_match_driven_by_its_own_loop_re_simulates(tmp_path):
    rng = np.random.default_rng(2)
    match = Match(4, 3, MatchRules(half_time=60, nr_extra_halfs=0, kick_off_wait=20), seed=11)
    recorder = match_log.MatchRecorder(match, teams=("a", "b"), seed=11)
    for seat in range(match.num_players):
        match.move(seat, -20.0 + seat, 5.0 - seat)
    match.move(0, float("nan"), 0.0)  # refused by the server, recorded all the same
    while not match.over:
        kinds = rng.choice([ActionType.DASH, ActionType.TURN, ActionType.KICK, ActionType.TACKLE], match.num_players)
        commands = np.column_stack(
            [kinds, rng.uniform(0.0, 100.0, match.num_players), rng.uniform(-90.0, 90.0, match.num_players)]
        )
        match.step(commands)
    log = recorder.finish()
    assert log.cycles > 120 and log.counts == (4, 3) and len(log.arrays["moves"]) == 8
    back = match_log.read(match_log.write(tmp_path / "bare.npz", log))
    assert match_log.check(back) == []


def _rewrite(source, target, replace: dict[str, bytes], drop: tuple[str, ...] = ()):
    """A copy of a match log with some members replaced and some left out."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as new:
        for info in old.infolist():
            if info.filename not in drop:
                new.writestr(info.filename, replace.get(info.filename) or old.read(info.filename))
    return target


def _header_bytes(header: dict) -> bytes:
    out = io.BytesIO()
    np.lib.format.write_array(out, np.frombuffer(json.dumps(header).encode(), dtype=np.uint8))
    return out.getvalue()


def test_damaged_and_mismatched_files_are_refused_with_their_reason(saved, tmp_path):
    with pytest.raises(ConfigError, match="no such match log"):
        match_log.read(tmp_path / "missing.npz")
    data = saved.read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ConfigError, match="not a Touchline match log"):
        match_log.read(tmp_path / "cut.npz")
    # a flipped byte inside the deflated players array: the zip's CRC (or the inflate) refuses it
    with zipfile.ZipFile(saved) as archive:
        member = archive.getinfo("players.npy")
    offset = member.header_offset + 30 + len(member.filename) + member.compress_size // 2
    flipped = bytearray(data)
    flipped[offset] ^= 0xFF
    (tmp_path / "flipped.npz").write_bytes(bytes(flipped))
    with pytest.raises(ConfigError, match="damaged match log: its 'players' array cannot be read"):
        match_log.read(tmp_path / "flipped.npz")
    header = match_log.read(saved).header
    for name, change, message in (
        ("counts", {"counts": [11, 10]}, "players has shape"),
        ("cycles", {"cycles": header["cycles"] + 3}, "commands has shape"),
        ("version", {"schema_version": 7}, "schema version 7"),
        ("score", {"score": [0, 4]}, r"the last score row \[2, 0\] is not the header's \[0, 4\]"),
    ):
        path = _rewrite(saved, tmp_path / f"{name}.npz", {"header.npy": _header_bytes({**header, **change})})
        with pytest.raises(ConfigError, match=message):
            match_log.read(path)
    without = _rewrite(saved, tmp_path / "without.npz", {}, drop=("moves.npy",))
    with pytest.raises(ConfigError, match="no 'moves' array"):
        match_log.read(without)
    # an HFO trials' log is another kind of file: named as such
    config = HFOConfig(trials=1, seed=1)
    trials = matchlog.play_trials(config, [teachers.make("teacher"), teachers.make("goalie")], range(1))
    hfo = matchlog.write(tmp_path / "hfo.npz", config, ServerParams(), ["teacher", "goalie"], trials)
    assert match_log.log_format(hfo) == matchlog.FORMAT and match_log.log_format(saved) == match_log.FORMAT
    with pytest.raises(ConfigError, match="HFO trials"):
        match_log.read(hfo)


def test_touchline_match_plays_prints_and_logs(tmp_path, capsys):
    out = tmp_path / "m.npz"
    args = [
        "--left",
        "formation",
        "--right",
        "formation-weak",
        "--half-time",
        "40",
        "--extra-halves",
        "0",
        "--players",
        "4",
    ]
    result = subprocess.run(
        [*TOUCHLINE, "match", *args, "--seed", "3", "--json", "--log", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["left"] == "formation" and summary["right"] == "formation-weak" and summary["seed"] == 3
    assert summary["cycles"] > 80 and summary["cycles_per_s"] > 0 and len(summary["score"]) == 2
    assert summary["calls"]["kick_off_l"] == 1 and summary["calls"]["time_over"] == 1
    log = match_log.read(out)
    assert log.cycles == summary["cycles"] and list(log.score) == summary["score"]
    assert match_log.check(log) == []
    # the table for people, and one-line errors (league.cli.main in this process: the same code)
    assert main(["match", *args, "--seed", "3"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0] == f"formation {summary['score'][0]} : {summary['score'][1]} formation-weak  (seed 3)"
    assert f"{summary['cycles']} cycles in" in text[1] and "cycles/s" in text[1] and "kick_off_l 1" in text[2]
    for bad, needle in ((["--left", "nobody"], "unknown team 'nobody'"), (["--log", "x.txt"], "an .npz file")):
        try:
            code = main(["match", "--half-time", "1", *bad])
        except SystemExit as exit:  # argparse's errors
            code = exit.code
        error = capsys.readouterr().err
        assert code == 2 and "Traceback" not in error and needle in error.strip().splitlines()[-1]


def test_replay_check_reads_a_full_match_log(saved, capsys):
    assert main(["replay", str(saved), "--check"]) == 0
    assert capsys.readouterr().out.strip() == "match: re-simulates bit for bit"
    assert main(["replay", f"{saved}#0", "--check"]) == 2
    assert "holds one match" in capsys.readouterr().err
