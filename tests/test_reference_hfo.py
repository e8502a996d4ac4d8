"""The reference harness on the real HFO (``TOUCHLINE_HFO_DIR``); skipped without it. One HFO
instance at a time: each test starts and stops its own."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import teachers
from sim.actions import Dash, Turn
from sim.hfo import OUTCOMES, HFOConfig
from sim.policy import Policy
from sim.reference import golden
from sim.reference.driver import run_trials_in_hfo
from sim.reference.locate import hfo_available
from sim.reference.rcg import parse_rcg
from sim.reference.rcl import parse_rcl
from sim.reference.record_golden import record_scenario, scenarios

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [
    pytest.mark.hfo,
    pytest.mark.skipif(not hfo_available(), reason="the real HFO is not here (set TOUCHLINE_HFO_DIR)"),
]


class Runner(Policy):
    """Dash, and turn every tenth cycle."""

    name = "runner"

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self.cycle = 0

    def act(self, observation):
        self.cycle += 1
        return Turn(40) if self.cycle % 10 == 0 else Dash(100, 0)


def _processes_on(port: int) -> list[str]:
    """Command lines of live processes started for this port (the server, the npcs, the launcher)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if f"server::port={port} " in command or f" -p {port} " in command or f"--port {port} " in command:
            found.append(command)
    return found


def test_a_policy_plays_trials_in_hfo_and_nothing_is_left_running(tmp_path):
    config = HFOConfig(trials=3, seed=5)
    run = run_trials_in_hfo(config, [Runner(), None], log_dir=tmp_path, logging=True)
    assert [r.trial for r in run.records] == [0, 1, 2]
    assert all(r.outcome in OUTCOMES for r in run.records)
    assert [r.cycles for r in run.records] == [e.duration for e in run.episodes]
    assert run.cycles > 0 and run.cycles_per_second > 0
    assert _processes_on(run.port) == [], "HFO's processes must all be gone after a run"
    game = parse_rcg(next(tmp_path.glob("*.rcg")))
    commands = parse_rcl(next(tmp_path.glob("*.rcl")))
    assert [p.name for p in game.enabled_players(-1)] == ["l11", "r1"]
    dashes = [c for c in commands.body_commands("base_left", 11).values() if c.name == "dash"]
    assert len(dashes) > 20 and all(c.numbers() == (100.0,) for c in dashes)
    # the trial log's ends are the cycles the referee called the outcomes at
    for episode in run.episodes:
        assert any(episode.result.split("-")[0] in message for message in commands.referee_at(episode.end))


def test_a_run_killed_with_sigterm_leaves_nothing_running(tmp_path):
    """``kill`` or ``timeout`` on a process playing in HFO: its launcher, server and npcs go too."""
    script = (
        "import sys, time\n"
        "from sim.reference.launcher import HFOOptions, HFOProcess\n"
        "with HFOProcess(HFOOptions(offense_agents=1, defense_npcs=1, trials=5)) as hfo:\n"
        "    print(hfo.port, flush=True)\n"
        "    time.sleep(120)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=ROOT)
    port = int(child.stdout.readline())
    deadline = time.monotonic() + 30
    while not _processes_on(port) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _processes_on(port), "HFO did not start"
    child.send_signal(signal.SIGTERM)
    assert child.wait(30) == 128 + signal.SIGTERM
    deadline = time.monotonic() + 10
    while _processes_on(port) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _processes_on(port) == [], "HFO's processes must go with the process that started them"


def test_touchlines_goalie_plays_as_hfos_goalie_agent_and_records(tmp_path):
    config = HFOConfig(trials=2, seed=2)
    run = run_trials_in_hfo(config, [teachers.make("offense"), teachers.make("goalie")], log_dir=tmp_path, record=True)
    assert run.options.agent_play_goalie and run.options.defense_agents == 1
    assert [(p.team, p.unum, p.agent) for p in run.seats] == [("offense", 11, True), ("defense", 1, True)]
    assert len(run.records) == 2
    assert list(tmp_path.glob("*.hfo")), "the server's trial log"
    assert any(tmp_path.rglob("*base_*")), "HFO's --record logs of the agents' states and actions"


def test_recording_a_scenario_gives_the_committed_golden_trace(tmp_path):
    scenario = next(s for s in scenarios() if s.name == "turn")
    (path,) = record_scenario(scenario, Path(os.environ["TOUCHLINE_HFO_DIR"]), tmp_path)
    fresh, committed = golden.load(path), golden.load(golden.GOLDEN_DIR / "turn.npz")
    for key, value in committed.arrays().items():
        assert np.array_equal(value, fresh.arrays()[key], equal_nan=True), key
    assert fresh.meta == committed.meta


def test_evaluate_with_the_hfo_engine_prints_the_same_table(capsys):
    from league.cli import main

    code = main(["evaluate", "--policy", "offense", "--trials", "2", "--engine", "hfo", "--defense", "npc", "--json"])
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert result["config"]["engine"] == "hfo" and result["policies"][0]["trials"] == 2
    assert set(result["policies"][0]["outcomes"]) == {o.name for o in OUTCOMES}
