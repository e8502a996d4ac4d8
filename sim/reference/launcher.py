"""Start and stop the real HFO: its launcher (``bin/HFO``), rcssserver, the trainer and the npcs.

HFO's launcher starts rcssserver, the trainer (as rcssserver's offline coach) and all 22 player
processes of the two teams; it moves the unused ones off the pitch and waits for one Python agent per
``--offense-agents``/``--defense-agents`` seat, in order, printing ``Waiting for player-controlled
agent`` before each. Rules this module keeps:

- it runs from a scratch directory: rcssserver writes its configuration into a folder literally
  named ``~`` under the current directory;
- it uses the given port and the next two (rcssserver's player, coach and online-coach ports), so
  concurrent runs are spaced 10 ports apart and a free block is looked for;
- it runs in its own process group and is stopped by that group (the launcher's id), never by a
  process name; ``HFOProcess`` is a context manager whose exit always stops it.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, fields
from pathlib import Path

from sim.params import ConfigError
from sim.reference.locate import find_hfo

PORT_SPACING = 10  #: HFO uses port .. port + 2; runs are spaced this far apart
FIRST_PORT = 6000


class HFOError(RuntimeError):
    """The real HFO failed or stopped answering; the message carries the end of its output."""


@dataclass(frozen=True)
class HFOOptions:
    """HFO's command line (``bin/HFO --help``), with its defaults except ``headless`` (always on)."""

    offense_agents: int = 1
    offense_npcs: int = 0
    defense_agents: int = 0
    defense_npcs: int = 1
    agent_play_goalie: bool = False
    trials: int = -1  #: negative: unlimited
    frames: int = -1  #: total frames before the server stops; negative: unlimited
    frames_per_trial: int = 1000
    untouched_time: int = 100
    #: 0: nobody on the ball; k: offense player k; more than the offense: a random one
    offense_on_ball: int = 0
    ball_x_min: float = 0.0
    ball_x_max: float = 0.2
    ball_y_min: float = -0.8
    ball_y_max: float = 0.8
    seed: int = -1  #: negative: from the clock
    fullstate: bool = False
    deterministic: bool = False  #: player_rand, ball_rand, kick_rand and wind_rand set to 0
    #: rcssserver's game log (.rcg) and command log (.rcl) in log_dir
    logging: bool = False
    #: HFO's agents' state and action logs (``--record``), in log_dir
    record: bool = False
    sync: bool = True

    def __post_init__(self):
        problems = []
        if not 0 <= self.offense_agents <= 10 or not 0 <= self.offense_npcs <= 10:
            problems.append("offense agents and npcs must be 0..10")
        if not 1 <= self.offense_agents + self.offense_npcs <= 10:
            problems.append("HFO needs 1..10 offense players")
        if not 0 <= self.defense_agents + self.defense_npcs <= 11 or min(self.defense_agents, self.defense_npcs) < 0:
            problems.append("HFO needs 0..11 defense players")
        if self.agent_play_goalie and self.defense_agents < 1:
            problems.append("agent_play_goalie needs a defense agent")
        if problems:
            raise ConfigError("HFO options: " + "; ".join(problems))

    @property
    def agents(self) -> int:
        return self.offense_agents + self.defense_agents

    def arguments(self, port: int, log_dir: Path) -> list[str]:
        """``bin/HFO``'s arguments for these options."""
        args = [
            "--headless",
            "--port",
            str(port),
            "--log-dir",
            str(log_dir),
            "--hfo-logging",  # the .hfo file: one line per trial with its start, end and outcome
            "--offense-agents",
            str(self.offense_agents),
            "--offense-npcs",
            str(self.offense_npcs),
            "--defense-agents",
            str(self.defense_agents),
            "--defense-npcs",
            str(self.defense_npcs),
            "--trials",
            str(self.trials),
            "--frames",
            str(self.frames),
            "--frames-per-trial",
            str(self.frames_per_trial),
            "--untouched-time",
            str(self.untouched_time),
            "--offense-on-ball",
            str(self.offense_on_ball),
            "--ball-x-min",
            repr(float(self.ball_x_min)),
            "--ball-x-max",
            repr(float(self.ball_x_max)),
            "--ball-y-min",
            repr(float(self.ball_y_min)),
            "--ball-y-max",
            repr(float(self.ball_y_max)),
            "--seed",
            str(self.seed),
        ]
        flags = {
            "agent_play_goalie": "--agent-play-goalie",
            "fullstate": "--fullstate",
            "deterministic": "--deterministic",
            "record": "--record",
        }
        args += [flag for name, flag in flags.items() if getattr(self, name)]
        if not self.logging:
            args.append("--no-logging")
        if not self.sync:
            args.append("--no-sync")
        return args

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _udp_port_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.bind(("", port))
        except OSError:
            return False
    return True


def free_port_block(start: int | None = None, attempts: int = 200) -> int:
    """The first port ``p`` (spaced ``PORT_SPACING`` apart, from ``start``) with ``p .. p + 2`` free."""
    if start is None:  # spread concurrent users over the range instead of all probing 6000 first
        start = FIRST_PORT + PORT_SPACING * (os.getpid() % 300)
    port = start
    for _ in range(attempts):
        if all(_udp_port_free(port + k) for k in range(3)):
            return port
        port += PORT_SPACING
        if port > 65000:
            port = FIRST_PORT
    raise HFOError(f"no free block of 3 UDP ports found from {start}")


class HFOProcess:
    """One run of HFO's launcher in a scratch directory; a context manager that always stops it.

    ``log_dir`` keeps the logs (.rcg, .rcl, .hfo, the agents' records) after the run; without it they
    live in the scratch directory and go with it."""

    def __init__(
        self,
        options: HFOOptions,
        hfo_dir: str | os.PathLike | None = None,
        *,
        log_dir: str | os.PathLike | None = None,
        port: int | None = None,
    ):
        self.options = options
        self.hfo_dir = find_hfo(hfo_dir)
        self.port = port
        self.scratch: Path | None = None
        self.log_dir = Path(log_dir).resolve() if log_dir is not None else None
        self.process: subprocess.Popen | None = None
        self.output_path: Path | None = None
        self._final_output = ""
        self._prompts_seen = 0
        self._started = False  #: counted in _exit_on_sigterm until stopped

    # -- lifetime ---------------------------------------------------------------------------------
    def start(self) -> HFOProcess:
        if not self._started:
            _exit_on_sigterm(True)
            self._started = True
        self.scratch = Path(tempfile.mkdtemp(prefix="touchline-hfo-"))
        if self.log_dir is None:
            self.log_dir = self.scratch / "log"
        self.log_dir.mkdir(parents=True, exist_ok=True)
        if self.port is None:
            self.port = free_port_block()
        self.output_path = self.scratch / "hfo.out"
        command = [
            sys.executable,
            "-u",
            str(self.hfo_dir / "bin" / "HFO"),
            *self.options.arguments(self.port, self.log_dir),
        ]
        with self.output_path.open("wb") as output:
            self.process = subprocess.Popen(
                command,
                cwd=self.scratch,
                stdout=output,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                start_new_session=True,  # its own process group: stopped as a whole by stop()
            )
        return self

    def __enter__(self) -> HFOProcess:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds for the launcher to end by itself (after its last trial)."""
        if self.process is None:
            return True
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return False
        return True

    def stop(self, grace: float = 3.0) -> None:
        """Stop the launcher and everything it started (its process group): SIGTERM, then SIGKILL.
        Removes the scratch directory (but not a ``log_dir`` given by the caller)."""
        process = self.process
        if process is not None:
            pgid = process.pid  # start_new_session: the group id is the launcher's pid
            try:
                os.killpg(pgid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline and (process.poll() is None or _group_alive(pgid)):
                time.sleep(0.05)
            if process.poll() is None or _group_alive(pgid):
                try:
                    os.killpg(pgid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            try:
                process.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                pass
            self.process = None
        if self.scratch is not None:
            self._final_output = self.output()
            shutil.rmtree(self.scratch, ignore_errors=True)  # a log_dir given by the caller is elsewhere
            self.scratch = self.output_path = None
        if self._started:
            self._started = False
            _exit_on_sigterm(False)

    # -- the launcher's output ----------------------------------------------------------------------
    def output(self) -> str:
        if self.output_path is None or not self.output_path.exists():
            return self._final_output
        return self.output_path.read_text(errors="replace")

    def output_tail(self, lines: int = 25) -> str:
        return "\n".join(self.output().splitlines()[-lines:])

    def wait_for_agent_prompt(self, timeout: float = 60.0) -> str:
        """Block until the launcher asks for the next agent (``Waiting for player-controlled agent``)
        and return that line; HFO assigns uniform numbers in connection order, so each agent
        connects only when asked."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            prompts = [line for line in self.output().splitlines() if "Waiting for player-controlled agent" in line]
            if len(prompts) > self._prompts_seen:
                self._prompts_seen += 1
                return prompts[self._prompts_seen - 1]
            if not self.running():
                raise HFOError("HFO stopped before asking for its agents:\n" + self.output_tail())
            time.sleep(0.05)
        raise HFOError(
            f"HFO did not ask for agent {self._prompts_seen + 1} within {timeout:.0f} s:\n" + self.output_tail()
        )


_SIGTERM_USERS = [0]  #: HFO instances started in this process and not yet stopped


def _raise_exit(signum, frame):
    raise SystemExit(128 + signum)


def _exit_on_sigterm(starting: bool) -> None:
    """While an HFO instance runs, SIGTERM (``kill``, ``timeout``, a supervisor) ends this process
    through ``SystemExit``, so the ``finally`` that stops HFO's process group runs; Python's default
    would end the process at once and leave rcssserver and its players running. Only from the main
    thread, and only over the default handler (a caller's own handler is left alone)."""
    if threading.current_thread() is not threading.main_thread():
        return
    if starting:
        _SIGTERM_USERS[0] += 1
        if _SIGTERM_USERS[0] == 1 and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            signal.signal(signal.SIGTERM, _raise_exit)
    else:
        _SIGTERM_USERS[0] = max(0, _SIGTERM_USERS[0] - 1)
        if _SIGTERM_USERS[0] == 0 and signal.getsignal(signal.SIGTERM) is _raise_exit:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
