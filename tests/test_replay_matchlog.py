"""Match logs re-simulate bit for bit; replays built from them pass ``rerun rrd verify``."""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tournament_files import GOALIE, TEACHER, policy, write_tournament

import teachers
from league import tournament as tournament_file
from league.report import write_report
from league.runner import run_tournament
from sim import matchlog
from sim.hfo import HFOConfig, run_trials
from sim.params import ConfigError, ServerParams
from sim.trial import CycleRecords

RERUN = str(Path(sys.executable).parent / "rerun")
TOUCHLINE = [sys.executable, "-m", "league.cli"]


def test_play_trials_equals_run_trials_and_logs_re_simulate(tmp_path):
    config = HFOConfig(offense=1, defense=1, trials=6, seed=21)
    policies = [teachers.make("offense"), teachers.make("goalie")]
    reference = [
        run_trials(config, [teachers.make("offense"), teachers.make("goalie")], first_trial=k, trials=1)[0]
        for k in range(6)
    ]
    logs = matchlog.play_trials(config, policies, range(6))
    assert [(r.outcome, r.cycles, r.scorer) for r in reference] == [
        (log.record.outcome, log.record.cycles, log.record.scorer) for log in logs
    ]
    path = matchlog.write(tmp_path / "log.npz", config, ServerParams(), ["offense", "goalie"], logs)
    with matchlog.MatchLog(path) as log:
        assert log.header["schema_version"] == matchlog.SCHEMA_VERSION
        assert log.header["writer"]["rerun_sdk"]
        for number in log.trials:
            stored = log.trial(number)
            record, digest = matchlog.resimulate(
                stored.config, stored.params, stored.info["seed"], stored.arrays["actions"]
            )
            assert (record.outcome.name, record.cycles) == (stored.info["outcome"], stored.info["cycles"])
            assert digest == stored.info["state_digest"]
            assert stored.arrays["players"].shape == (stored.info["cycles"] + 1, 2, 4)
            # a changed command changes the digest: the check is not vacuous
            bent = stored.arrays["actions"].copy()
            bent[0, 0] = [0, 100.0, 90.0]
            assert matchlog.resimulate(stored.config, stored.params, stored.info["seed"], bent)[1] != digest


def test_unknown_schema_versions_and_junk_are_refused(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ConfigError, match="not a Touchline match log"):
        matchlog.MatchLog(junk)
    header = {"format": matchlog.FORMAT, "schema_version": 99, "trials": []}
    future = tmp_path / "future.npz"
    np.savez(future, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8))
    with pytest.raises(ConfigError, match="schema version 99"):
        matchlog.MatchLog(future)


@pytest.fixture(scope="module")
def small_tournament(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    path = write_tournament(
        folder / "t.toml",
        name="replays",
        seed=5,
        trials=4,
        store="r.sqlite",
        hfo={"offense": 2, "defense": 2},
        execution={"workers": 1, "batch": 4},
        participants=[TEACHER, policy("offense", "offense"), GOALIE, policy("defender", "defense")],
        lineups=[{"name": "keeper+back", "side": "defense", "members": ["goalie", "defender"]}],
    )
    run_tournament(tournament_file.load(path), progress=False)
    return path


def test_replay_cli_checks_and_writes_verified_rrd(small_tournament, tmp_path):
    out = tmp_path / "rrd"
    result = subprocess.run(
        [
            *TOUCHLINE,
            "replay",
            str(small_tournament),
            "--pairing",
            "teacher v keeper+back",
            "--limit",
            "0",
            "--save",
            str(out),
            "--check",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("re-simulates bit for bit") == 4
    files = sorted(out.glob("*.rrd"))
    assert len(files) == 4
    verify = subprocess.run([RERUN, "rrd", "verify", *map(str, files)], capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    # the recording holds what the blueprint lays out
    printed = subprocess.run([RERUN, "rrd", "print", str(files[0])], capture_output=True, text=True, timeout=60)
    for entity in ("pitch/players", "pitch/ball_trail", "pitch/view_cones", "referee", "stamina/O1", "action/type/G1"):
        assert entity in printed.stdout


def test_single_trial_reference_and_report(small_tournament, tmp_path):
    store = small_tournament.parent / "r.sqlite"
    target = tmp_path / "one.rrd"
    result = subprocess.run(
        [
            *TOUCHLINE,
            "replay",
            str(store),
            "--pairing",
            "offense v defender",
            "--trial",
            "2",
            "--save",
            str(target),
            "--no-cones",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert subprocess.run([RERUN, "rrd", "verify", str(target)], capture_output=True, timeout=60).returncode == 0
    bad = subprocess.run(
        [*TOUCHLINE, "replay", str(store), "--pairing", "nobody-here"], capture_output=True, text=True, timeout=60
    )
    assert bad.returncode == 2 and "no pairing 'nobody-here'" in bad.stderr

    report, text = write_report(store, tmp_path / "report", html_page=True, bootstrap_samples=20)
    assert {p.name for p in report.parent.glob("*.png")} == {"outcomes.png", "ratings.png", "crosstable.png"}
    body = report.read_text()
    assert "keeper+back" in body and "Holm" in body
    # the HTML page stands alone: rendered markdown (tables, code spans), the plots embedded
    page = (report.parent / "report.html").read_text()
    assert "`" not in page and f"<code>{store}</code>" in page
    assert page.count("<table>") == body.count("\n|---") and "<th>offense \\ defense</th>" in page
    embedded = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert [alt for alt, _ in embedded] == ["outcomes per offense line-up", "crosstable", "ratings"]
    assert base64.b64decode(embedded[0][1]) == (report.parent / "outcomes.png").read_bytes()
    assert ".png" not in page.replace("image/png", "")
    analysis = json.loads((report.parent / "analysis.json").read_text())
    assert len(analysis["pairings"]) == 6  # 2 offense line-ups x (goalie, defender, keeper+back)
    assert sum(p["summary"]["trials"] for p in analysis["pairings"]) == 24
    assert "teacher" in text and "offense" in text


def test_serve_live_save_streams_a_session_to_a_verified_rrd(tmp_path):
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    config = tmp_path / "serve.toml"
    config.write_text('[hfo]\ntrials = 2\nseed = 4\n[seats]\noffense = ["teacher"]\ndefense = ["goalie"]\n')
    out = tmp_path / "live.rrd"
    result = subprocess.run(
        [
            *TOUCHLINE,
            "serve",
            "--config",
            str(config),
            "--listen",
            f"tcp/127.0.0.1:{port}",
            "--live-save",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    _assert_a_live_recording(out)


def test_a_live_stream_draws_an_in_process_run_too(tmp_path):
    """The live view is a trial-loop observer: the same recording from run_trials as from serve."""
    from league.live import LiveStream

    config = HFOConfig(trials=2, seed=4)
    out = tmp_path / "local.rrd"
    live = LiveStream(config, ServerParams(), ["teacher", "goalie"], save=out)
    records = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], observers=[CycleRecords(live)])
    live.close()
    assert live.session_cycle == sum(record.cycles for record in records)
    _assert_a_live_recording(out)


def _assert_a_live_recording(out):
    from rerun.chunk import RrdReader

    verify = subprocess.run([RERUN, "rrd", "verify", str(out)], capture_output=True, text=True, timeout=60)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    # the live recording holds the replay's entities (drawn by the same functions), on the session timeline
    chunks = [chunk for chunk in RrdReader(out).stream() if not chunk.is_static]
    timed = {str(chunk.entity_path) for chunk in chunks}
    assert {
        "/pitch/players",
        "/pitch/ball",
        "/pitch/bodies",
        "/pitch/view_cones",
        "/pitch/ball_trail",
        "/referee",
        "/stamina/O1",
        "/action/type/G1",
        "/pitch/kickable",
        "/pitch/stamina/level",
        "/pitch/scoreboard",
        "/match",
    } <= timed, timed
    assert all("session_cycle" in chunk.timeline_names for chunk in chunks if str(chunk.entity_path) != "/__properties")
