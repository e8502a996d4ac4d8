"""Helpers for the server and protocol tests: free loopback ports, server and agent processes that
are waited on by what they print (never by sleeping), a zenoh session for the test itself."""

from __future__ import annotations

import json
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import zenoh

from sim.server import zenoh_config

ROOT = Path(__file__).resolve().parents[1]
TOUCHLINE = [sys.executable, "-m", "league.cli"]


def free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


class Process:
    """A child process whose output lines are collected by a thread, so tests can wait for a line."""

    def __init__(self, args: list[str], cwd: Path = ROOT):
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.popen = subprocess.Popen(
            args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
        )
        self.lines: list[str] = []
        self._new = queue.SimpleQueue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.append(line.rstrip("\n"))
            self._new.put(line)
        self._new.put(None)

    def wait_for(self, text: str, timeout: float = 90.0) -> str:
        """The first output line containing ``text``; fails with the whole output if none comes."""
        end = time.monotonic() + timeout
        seen = 0
        while True:
            for line in self.lines[seen:]:
                if text in line:
                    return line
            seen = len(self.lines)
            try:
                if self._new.get(timeout=max(0.01, end - time.monotonic())) is None and seen == len(self.lines):
                    raise AssertionError(f"exited ({self.popen.wait()}) without printing {text!r}:\n" + self.output)
            except queue.Empty:
                raise AssertionError(f"no {text!r} within {timeout} s:\n" + self.output) from None
            if time.monotonic() > end:
                raise AssertionError(f"no {text!r} within {timeout} s:\n" + self.output)

    @property
    def output(self) -> str:
        return "\n".join(self.lines)

    def finish(self, timeout: float = 90.0) -> int:
        try:
            code = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.send_signal(signal.SIGUSR1)  # the CLI's faulthandler: every thread's stack
            time.sleep(2)
            raise AssertionError(f"still running after {timeout} s; its stacks at the end:\n" + self.output) from None
        self._reader.join(5)
        return code

    def kill(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait(10)


def write_config(path: Path, *, offense=("remote",), defense=("remote",), fallback="noop", **sections) -> Path:
    """A serve config; ``sections`` are ``{"hfo": {...}, "serve": {...}}``."""

    def value(v):
        return json.dumps(v) if not isinstance(v, bool) else str(v).lower()

    lines = []
    for name, table in sections.items():
        lines.append(f"[{name}]")
        lines += [f"{key} = {value(v)}" for key, v in table.items()]
    lines += [
        "[seats]",
        f"offense = {json.dumps(list(offense))}",
        f"defense = {json.dumps(list(defense))}",
        f"fallback = {json.dumps(fallback)}",
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def start_server(config: Path, endpoint: str, *extra: str) -> Process:
    server = Process(TOUCHLINE + ["serve", "--config", str(config), "--listen", endpoint, *extra])
    server.wait_for("ready", timeout=120)  # a loaded machine recompiling the engine's kernels takes long
    return server


def start_agent(endpoint: str, policy: str, team: str, *extra: str) -> Process:
    return Process(TOUCHLINE + ["play", "--policy", policy, "--team", team, "--connect", endpoint, *extra])


def open_session(endpoint: str) -> zenoh.Session:
    return zenoh.open(zenoh_config(connect=[endpoint]))


def query_json(session: zenoh.Session, key: str, payload: str | bytes | None = None, timeout: float = 10.0):
    """The first reply to a query, as ``("ok" | "err", decoded JSON)``; retries while nothing answers
    (a queryable takes a moment to be known to a new session, and a loaded machine may answer after
    the query's own 2 s: zenoh's ``Timeout`` error, which is not JSON, is no answer)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for reply in session.get(key, payload=payload, timeout=2.0):
            if reply.ok is not None:
                return "ok", json.loads(reply.ok.payload.to_bytes())
            try:
                return "err", json.loads(reply.err.payload.to_bytes())
            except ValueError:  # zenoh's own error (the query timed out): ask again
                break
    raise AssertionError(f"nobody answered a query on {key}")


def start_router(config: Path) -> Process:
    """A zenoh router (examples/zenoh_router.py: a Python session in router mode) on ``config``."""
    router = Process([sys.executable, str(ROOT / "examples" / "zenoh_router.py"), "--config", str(config)])
    router.wait_for("router ready")
    return router


def client_config(path: Path, endpoint: str, user: str, password: str) -> Path:
    """A zenoh client config that connects to ``endpoint`` as ``user``."""
    config = {
        "mode": "client",
        "connect": {"endpoints": [endpoint]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {"auth": {"usrpwd": {"user": user, "password": password}}},
    }
    path.write_text(json.dumps(config))
    return path
