"""Real-time mode: cycles run on the clock (100 ms), whatever the agents do. An agent that is joined
but silent, or one whose policy takes longer than a cycle, neither stretches the cycle nor gets its
late action played: the seat plays NOOP, is told ``late``, and the late action is refused."""

from __future__ import annotations

import json
import signal
import statistics
import threading
import time

import numpy as np
from server_support import free_endpoint, open_session, start_server, write_config

import teachers
from agents.client import Client
from sim.actions import ActionType
from sim.server import Keys

CYCLE_S = 0.1
POLICY_S = 0.25  # the slow agent's thinking time: two and a half cycles


class Slow(teachers.Teacher):
    def act(self, observation):
        time.sleep(POLICY_S)
        return super().act(observation)


def _frames_until(frames: list, count: int, timeout: float = 10.0) -> list:
    """Wait until ``count`` more monitor frames have come; returns those frames."""
    start = len(frames)
    end = time.monotonic() + timeout
    while len(frames) < start + count:
        assert time.monotonic() < end, f"only {len(frames) - start} of {count} cycles in {timeout} s"
        time.sleep(0.02)
    return frames[start : start + count]


def _assert_on_the_clock(frames: list, what: str) -> None:
    gaps = np.diff([arrived for arrived, _ in frames])
    assert 0.8 * CYCLE_S < statistics.median(gaps) < 1.6 * CYCLE_S, f"{what}: cycles every {gaps}"
    assert max(gaps) < 2 * POLICY_S, f"{what}: a cycle waited for the agent ({max(gaps):.3f} s)"


def _assert_noop_and_late(frames: list, what: str) -> None:
    for _, frame in frames:
        if frame["status"] == "IN_GAME" and frame["cycle"] > 1:
            assert frame["actions"][0][0] == ActionType.NOOP, f"{what}: {frame['actions'][0]}"
            assert 0 in frame["late"], f"{what}: cycle {frame['cycle']} not reported late"


def test_realtime_cycles_run_on_the_clock_and_late_actions_are_noops(tmp_path):
    config = write_config(
        tmp_path / "serve.toml",
        defense=["goalie"],
        hfo={"trials": 100000, "seed": 4, "frames_per_trial": 100000},
        serve={"mode": "realtime", "cycle_ms": CYCLE_S * 1000},
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    keys = Keys("touchline", "match")
    session = open_session(endpoint)
    frames: list = []
    watcher = session.declare_subscriber(
        keys.monitor, lambda sample: frames.append((time.monotonic(), json.loads(sample.payload.to_bytes())))
    )
    client = Client([endpoint], team="offense", name="slow")
    player = None
    try:
        seat = client.join()
        assert seat.reply["mode"] == "realtime" and seat.reply["cycle_ms"] == CYCLE_S * 1000
        # 1. joined but silent: the match runs on the clock and the seat plays NOOP, reported late
        absent = _frames_until(frames, 8)
        _assert_on_the_clock(absent, "absent agent")
        _assert_noop_and_late(absent, "absent agent")
        # 2. a policy slower than a cycle: its actions arrive after their cycle, are refused, and
        # never stretch a cycle; the client acts on the newest observation only
        player = threading.Thread(target=client.play, args=(Slow(),), daemon=True)
        player.start()
        slow = _frames_until(frames, 12)
        _assert_on_the_clock(slow, "slow agent")
        _assert_noop_and_late(slow, "slow agent")
        end = time.monotonic() + 5
        while client.error_counts["past_cycle"] < 2:
            assert time.monotonic() < end, f"late actions were not refused: {list(client.errors)}"
            time.sleep(0.02)
        assert client.error_counts["late"] >= 10
        refused = next(e for e in client.errors if e["error"] == "past_cycle")
        assert "refused" in refused["detail"] and refused["seat"] == 0
        server.popen.send_signal(signal.SIGTERM)
        assert server.finish(20) == 0, server.output
        player.join(10)
        assert not player.is_alive() and client.end_reason.startswith("server shutdown")
    finally:
        watcher.undeclare()
        session.close()
        client.close()
        server.kill()
