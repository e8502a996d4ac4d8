"""One agent seat of the real HFO: a process of its own around HFO's Python API (``hfo.py``).

Each seat runs in its own process, not a thread: ``libhfo_c.so`` keeps process-wide state (librcsc's
``ServerParam``/``PlayerParam`` singletons, HFO's ``Strategy`` and ``KickTable`` singletons used by
``Agent::actionImpl``, see HFO ``src/agent.cpp``) that two ``HFOEnvironment`` objects in one process
would share and update from two threads, and its errors end the process with ``exit(1)``
(``HFOEnvironment::connectToServer`` in HFO ``src/HFO.cpp``). ``hfo.py`` calls it through ctypes.

The seat process only relays: the policy runs in the parent, which sends one action per cycle and
receives the status and the next state. Actions are Touchline's ``Action``; ``hfo_action`` maps them
one to one to HFO's low-level actions (``Seat.send_hfo`` sends HFO's numbers as they are, for the
high-level actions of ``sim.highlevel``).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import socket
import subprocess
import sys
from multiprocessing.connection import Connection
from pathlib import Path

import numpy as np

from sim.actions import Action, ActionType
from sim.reference.launcher import HFOError

#: HFO's Python API: feature sets and statuses (``hfo.py``)
LOW_LEVEL_FEATURE_SET, HIGH_LEVEL_FEATURE_SET = 0, 1
FEATURE_SETS = {"low": LOW_LEVEL_FEATURE_SET, "high": HIGH_LEVEL_FEATURE_SET}
IN_GAME, GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME, SERVER_DOWN = range(6)
HFO_QUIT = 14


def hfo_action(action: Action) -> tuple[int, tuple[float, ...]]:
    """HFO's ``act`` arguments for a sanitized Touchline action.

    DASH(power, direction), TURN(direction), TACKLE(direction) and KICK(power, direction) keep their
    numbers. HFO's TURN is the angle to turn by: librcsc's ``ActionEffector::setTurn`` multiplies it
    by ``1 + inertia_moment * speed`` (and clips it to the moment range) before sending it, so the
    server's command log shows the moment. HFO's CATCH has no argument: librcsc's
    ``ActionEffector::setCatch`` aims at the ball itself, so a Touchline catch direction is dropped.
    NOOP sends no body command (librcsc then sends ``(turn 0)``)."""
    kind = ActionType(int(action[0]))
    power, direction = float(action[1]), float(action[2])
    if kind == ActionType.DASH:
        return 0, (power, direction)
    if kind == ActionType.TURN:
        return 1, (direction,)
    if kind == ActionType.TACKLE:
        return 2, (direction,)
    if kind == ActionType.KICK:
        return 3, (power, direction)
    if kind == ActionType.CATCH:
        return 12, ()
    return 13, ()


def load_hfo_module(hfo_dir: str | os.PathLike):
    """Import ``hfo_dir/hfo`` (HFO's Python package) under the name ``hfo``."""
    package = Path(hfo_dir) / "hfo"
    spec = importlib.util.spec_from_file_location(
        "hfo", package / "__init__.py", submodule_search_locations=[str(package)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["hfo"] = module
    spec.loader.exec_module(module)
    return module


def _seat_main(
    connection: Connection, hfo_dir: str, port: int, team: str, goalie: bool, features: int, record_dir: str
):
    """The seat process: connect, report the first state, then relay actions until told to quit."""
    try:
        hfo = load_hfo_module(hfo_dir)
        env = hfo.HFOEnvironment()
        config_dir = str(Path(hfo_dir) / "bin" / "teams" / "base" / "config" / "formations-dt")
        env.connectToServer(features, config_dir, port, "localhost", team, goalie, record_dir)
        connection.send(("ready", int(env.getUnum()), np.array(env.getState(), dtype=np.float64)))
        while True:
            message = connection.recv()
            if message[0] == "act":
                _, action, params = message
                env.act(action, *params)
                status = int(env.step())
                connection.send(("step", status, np.array(env.getState(), dtype=np.float64)))
            else:  # "quit"
                connection.send(("bye",))
                env.act(HFO_QUIT)
                env.step()  # executes the QUIT: librcsc says (bye) to the server
                return
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        return


def main(argv: list[str] | None = None) -> None:
    """``python -m sim.reference.seat FD HFO_DIR PORT TEAM GOALIE FEATURES RECORD_DIR``: the seat
    process, talking to its parent over the inherited socket ``FD``."""
    parser = argparse.ArgumentParser()
    for name in ("fd", "hfo_dir", "port", "team", "goalie", "features", "record_dir"):
        parser.add_argument(name)
    args = parser.parse_args(argv)
    connection = Connection(int(args.fd))
    _seat_main(
        connection, args.hfo_dir, int(args.port), args.team, args.goalie == "1", int(args.features), args.record_dir
    )


class Seat:
    """The parent's handle on one seat process: ``python -m sim.reference.seat`` (a plain subprocess,
    so that it imports nothing of the caller's program), with a socket pair to talk over."""

    def __init__(
        self,
        hfo_dir: Path,
        port: int,
        team: str,
        goalie: bool,
        features: str,
        output: Path,
        record_dir: Path | None = None,
    ):
        ours, theirs = socket.socketpair()
        self.output = output
        command = [
            sys.executable,
            "-m",
            "sim.reference.seat",
            str(theirs.fileno()),
            str(hfo_dir),
            str(port),
            team,
            "1" if goalie else "0",
            str(FEATURE_SETS[features]),
            str(record_dir or ""),
        ]
        root = str(Path(__file__).resolve().parents[2])  # the seat imports sim from this same tree
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
        with output.open("ab") as log:  # librcsc prints to the C streams: keep it out of the caller's terminal
            self.process = subprocess.Popen(
                command, pass_fds=(theirs.fileno(),), stdout=log, stderr=subprocess.STDOUT, env=environment
            )
        theirs.close()
        self.connection = Connection(ours.detach())
        self.unum: int | None = None

    def _receive(self, timeout: float, what: str):
        if not self.connection.poll(timeout):
            raise HFOError(f"an HFO agent seat did not answer within {timeout:.0f} s ({what})")
        try:
            return self.connection.recv()
        except EOFError as error:
            tail = self.output.read_text(errors="replace")[-2000:] if self.output.exists() else ""
            raise HFOError(f"an HFO agent seat process ended ({what}):\n{tail}") from error

    def wait_ready(self, timeout: float) -> np.ndarray:
        kind, unum, state = self._receive(timeout, "connecting")
        self.unum = unum
        return state

    def send(self, action: Action) -> None:
        self.send_hfo(*hfo_action(action))

    def send_hfo(self, number: int, params: tuple[float, ...] = ()) -> None:
        """Send HFO's own ``act`` arguments (a high-level action: ``sim.reference.driver``)."""
        self.connection.send(("act", int(number), tuple(float(value) for value in params)))

    def receive(self, timeout: float) -> tuple[int, np.ndarray]:
        _, status, state = self._receive(timeout, "stepping")
        return status, state

    def close(self, timeout: float = 2.0) -> None:
        """Tell the seat to quit; end its process if it does not."""
        if self.process.poll() is None:
            try:
                self.connection.send(("quit",))
                if self.connection.poll(timeout):
                    self.connection.recv()
            except (BrokenPipeError, EOFError, OSError):
                pass
        for stop in (None, self.process.terminate, self.process.kill):
            if stop is not None:
                stop()
            try:
                self.process.wait(timeout)
                break
            except subprocess.TimeoutExpired:
                continue
        self.connection.close()


if __name__ == "__main__":
    main()
