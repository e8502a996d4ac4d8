"""Full matches on the real rcssserver, kept as golden files for Touchline's full-match referee.

``record_match`` starts rcssserver in a scratch directory as a normal match server (HFO mode off, no
trainer: rcssserver's own referees, ``src/referee.cpp``), in synchronous and automatic mode (it kicks
off by itself once all 22 players are on, ``Stadium::checkAutoMode`` in ``src/stadium.cpp``, and exits
``game_over_wait`` steps after ``time_over``), connects two agent2d ``base`` teams of 11 (HFO's
``sample_player``, the goalie with ``-g``, started as HFO's ``Teams.py`` starts them, one at a time so
that uniform numbers follow connection order), waits for the end and turns the game log (``.rcg``)
and command log (``.rcl``) into one file:

- ``time`` (rows,): the cycle of each show, in file order. rcssserver writes no show in
  ``before_kick_off`` and one show only in ``time_over`` (``Logger::writeGameLog``), one per step
  otherwise; while time is stopped (``goal_X``, ``offside_X``, ``foul_charge_X``, ``foul_push_X``,
  ``back_pass_X``, ``free_kick_fault_X``, ``catch_fault_X``: ``Stadium::step``) the objects still
  move and the cycle repeats: a goal, found by the step's referees, gives 51 shows of ``goal_X`` at
  one cycle; a foul, a back pass or an offside, called at a command between steps (a tackle, a
  goalie's catch, an offside player's kick), a ``play_on`` show and 30 of the stopped mode at one
  cycle (the default waits);
- ``playmode`` (rows,): the play mode in force at the end of the show's step (the last
  ``(playmode ...)`` line before the show; the game log writes a change with the next show, at that
  show's cycle), as an index into ``playmode_names``, which is rcssserver's ``PlayMode`` enum
  (``src/types.h``), so the values are rcssserver's own;
- ``mode_changes`` (n, 3): every play mode the referee set, in order, ``[cycle, stoppage step, mode
  index]``: the ``before_kick_off`` the server starts in (``0, 0``), then the command log's
  ``(referee ...)`` lines that set a mode (``Stadium::changePlayMode`` names each mode except
  ``goal_X``, which ``TouchRef::announceGoal`` calls ``goal_X_N``); it holds what no show saw
  (``before_kick_off`` at half time);
- ``score`` (rows, 2): left and right goals at the show;
- ``ball`` (rows, 4): x, y, vx, vy; ``players`` (rows, 22, 5): x, y, vx, vy, body degrees, left
  uniform numbers 1..11 then right 1..11; ``player_type`` (rows, 22); ``state`` (rows, 22) the state
  bits (``sim.reference.rcg.STATE_BITS``); ``counts`` (rows, 22, 11) the command counters named by
  ``count_names``;
- every ``move`` command of the command log (before each kick-off, and a goalie's after a catch):
  ``move_time`` (m, 2) its cycle and stoppage step, ``move_player`` (m,) the mover's column (0..21),
  ``move_xy`` (m, 2) its arguments (in the mover's own coordinates: its own half has x < 0);
- ``meta``: JSON with the match's options, the server's command line and version, the team names,
  the log's whole ``server_param``, ``player_param`` and ``player_types`` (the heterogeneous types,
  drawn when the server starts; with no coach to choose, ``Team::assignPlayerTypes`` gives each
  side's goalie type 0 and uniform numbers 2..11 types 1..10 at the first kick-off:
  ``player_type``), the command log's referee calls (``referee``: cycle, stoppage step, message:
  play modes, ``goal_l_1``, ``yellow_card_r_6``, ``goalie_catch_ball_r``, ``half_time``,
  ``time_up``, ...) and the game log's messages (``messages``: row of the next show, cycle, text).

``python -m sim.reference.record_match --summary FILE`` prints how often each play mode was entered
and the final score. rcssserver's ``half_time`` is in seconds of 10 cycles; ``--half-time`` here is
in cycles and must be a multiple of 10.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.match import MODE_NAMES
from sim.reference.launcher import HFOError, _exit_on_sigterm, _group_alive, _udp_port_free, free_port_block
from sim.reference.locate import find_hfo
from sim.reference.rcg import GameLog, parse_rcg
from sim.reference.rcl import parse_rcl

TEAMS = ("base_left", "base_right")
COUNT_NAMES = (
    "kick",
    "dash",
    "turn",
    "catch",
    "move",
    "turn_neck",
    "change_view",
    "say",
    "tackle",
    "pointto",
    "attentionto",
)
#: rcssserver's play modes in the order of its ``PlayMode`` enum (``src/types.h`` ``PLAYMODE_STRINGS``):
#: a file's ``playmode`` values are these indices, so they are rcssserver's own numbers
PLAYMODE_NAMES = MODE_NAMES
FIRST_PORT = 7400  #: far from HFO's usual 6000 block
CYCLES_PER_SECOND = 10  #: rcssserver's default sim_step of 100 ms: half_time is in seconds


@dataclass(frozen=True)
class MatchOptions:
    """What a recorded match is played with (rcssserver's ``server::`` options)."""

    half_time: int = 3000  #: cycles per normal half
    halves: int = 2  #: nr_normal_halfs
    extra_halves: int = 0  #: nr_extra_halfs (played only after a draw)
    penalties: bool = False  #: penalty_shoot_outs after a draw
    seed: int = 1  #: rcssserver's random_seed (the players keep their own randomness)
    kick_off_wait: int = 50  #: steps in before_kick_off once all 22 players are on
    game_over_wait: int = 20  #: steps in time_over before the server exits

    def __post_init__(self):
        problems = []
        if self.half_time <= 0 or self.half_time % CYCLES_PER_SECOND:
            problems.append(
                f"half_time must be a positive multiple of {CYCLES_PER_SECOND} cycles, not {self.half_time}"
            )
        if self.halves < 1 or self.extra_halves < 0:
            problems.append("a match needs at least one normal half and no negative extra halves")
        if self.kick_off_wait < 1 or self.game_over_wait < 1:
            problems.append("kick_off_wait and game_over_wait must be at least 1 step")
        if problems:
            raise ValueError("match options: " + "; ".join(problems))

    @property
    def cycles(self) -> int:
        """The cycles of normal time (extra halves come only after a draw)."""
        return self.half_time * self.halves

    def server_arguments(self, port: int, log_dir: Path) -> list[str]:
        options = {
            "port": port,
            "coach_port": port + 1,
            "olcoach_port": port + 2,
            "coach": 0,
            "hfo": 0,
            "synch_mode": 1,
            "auto_mode": 1,
            "half_time": self.half_time // CYCLES_PER_SECOND,
            "nr_normal_halfs": self.halves,
            "nr_extra_halfs": self.extra_halves,
            "penalty_shoot_outs": int(self.penalties),
            "kick_off_wait": self.kick_off_wait,
            "connect_wait": 10**8,  # never kick off before all 22 are on (steps run fast while few are)
            "game_over_wait": self.game_over_wait,
            "random_seed": self.seed,
            "game_logging": 1,
            "text_logging": 1,
            "game_log_dir": log_dir,
            "text_log_dir": log_dir,
            "game_log_compression": 0,
            "text_log_compression": 0,
            "game_log_fixed": 1,
            "text_log_fixed": 1,
            "game_log_fixed_name": "match",
            "text_log_fixed_name": "match",
        }
        return [f"server::{name}={value}" for name, value in options.items()]

    def as_dict(self) -> dict:
        return {
            "half_time": self.half_time,
            "nr_normal_halfs": self.halves,
            "nr_extra_halfs": self.extra_halves,
            "penalty_shoot_outs": self.penalties,
            "random_seed": self.seed,
            "kick_off_wait": self.kick_off_wait,
            "game_over_wait": self.game_over_wait,
        }


@dataclass
class Recorded:
    """One match's logs after the server exited, and how long it took."""

    rcg: Path
    rcl: Path
    command: list[str]
    version: str
    wall_s: float
    options: MatchOptions
    port: int


def _player_command(hfo_dir: Path, team: str, port: int, goalie: bool, log_dir: Path) -> list[str]:
    """agent2d's command line as HFO's ``Teams.Agent2d`` builds it."""
    base = hfo_dir / "bin" / "teams" / "base"
    command = [
        str(base / "sample_player"),
        "-t",
        team,
        "-p",
        str(port),
        "--config_dir",
        f"{base}/config/formations-dt",
        "--log_dir",
        str(log_dir),
        "--player-config",
        f"{base}/config/player.conf",
    ]
    return command + (["-g"] if goalie else [])


def _stop_groups(processes: list[subprocess.Popen], grace: float = 3.0) -> None:
    """SIGTERM each process's own group (each is started in a new session), then SIGKILL what is left."""
    groups = [process.pid for process in processes]
    for pgid in groups:
        try:
            os.killpg(pgid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and any(_group_alive(pgid) for pgid in groups):
        time.sleep(0.05)
    for pgid in groups:
        if _group_alive(pgid):
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    for process in processes:
        try:
            process.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            pass


class RcssServer:
    """rcssserver playing one match from a scratch directory (it writes its configuration into a
    folder named ``~`` there), and agent2d players joining it; each process in its own process
    group, and every group stopped on leaving, whatever happens. ``log_dir``: where its ``.rcg``
    and ``.rcl`` go (default: ``logs`` in the scratch directory, removed with it)."""

    def __init__(self, root: Path, options: MatchOptions, port: int, log_dir: Path | None = None, *, nice: int = 10):
        self.root, self.port = root, port
        self.scratch = Path(tempfile.mkdtemp(prefix="touchline-match-"))
        self.log_dir = log_dir if log_dir is not None else self.scratch / "logs"
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.prefix = ["nice", "-n", str(nice)] if nice else []
        self.command = [str(root / "bin" / "rcssserver"), *options.server_arguments(port, self.log_dir)]
        self.output_path = self.scratch / "server.out"
        self.server: subprocess.Popen | None = None
        self.players: list[subprocess.Popen] = []
        self.players_log = self.scratch / "players"

    def __enter__(self) -> RcssServer:
        _exit_on_sigterm(True)
        try:
            with self.output_path.open("wb") as output:
                self.server = subprocess.Popen(
                    self.prefix + self.command,
                    cwd=self.scratch,
                    stdout=output,
                    stderr=subprocess.STDOUT,
                    stdin=subprocess.DEVNULL,
                    start_new_session=True,
                )
            deadline = time.monotonic() + 30.0
            while _udp_port_free(self.port):  # its output is buffered: the bound port says it is up
                if self.server.poll() is not None or time.monotonic() > deadline:
                    raise HFOError("rcssserver did not open its port:\n" + self.output()[-2000:])
                time.sleep(0.05)
            self.players_log.mkdir()
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc) -> None:
        _stop_groups([process for process in (self.server, *self.players) if process is not None])
        _exit_on_sigterm(False)
        shutil.rmtree(self.scratch, ignore_errors=True)

    def output(self) -> str:
        return self.output_path.read_text(errors="replace")

    def tail(self, lines: int = 20) -> str:
        return "\n".join(self.output().splitlines()[-lines:])

    def add_agent2d(self, team: str, unum: int) -> None:
        """Start agent2d's player ``unum`` of ``team`` (1 the goalie) and wait until the server has
        connected it under that number."""
        with open(os.devnull, "wb") as devnull:
            self.players.append(
                subprocess.Popen(
                    self.prefix + _player_command(self.root, team, self.port, unum == 1, self.players_log),
                    cwd=self.scratch,
                    stdout=devnull,
                    stderr=devnull,
                    stdin=subprocess.DEVNULL,
                    start_new_session=True,
                )
            )
        deadline = time.monotonic() + 60.0
        while f"player ({team} {unum}) connected." not in self.output():
            if self.server.poll() is not None:
                raise HFOError("rcssserver stopped early:\n" + self.tail())
            if time.monotonic() > deadline:
                raise HFOError(f"agent2d player {team} {unum} did not connect:\n" + self.output()[-2000:])
            time.sleep(0.05)

    def wait_over(self, timeout: float) -> str:
        """Wait for the match to end; its output, or ``HFOError`` if it ended before the game was over."""
        try:
            self.server.wait(timeout=timeout)
        except subprocess.TimeoutExpired as error:
            raise HFOError(f"the match did not end within {timeout:.0f} s") from error
        text = self.output()
        if self.server.returncode != 0 or "Game Over" not in text:
            raise HFOError(
                f"rcssserver ended with code {self.server.returncode} before the game was over:\n" + self.tail()
            )
        return text


def play_match(
    hfo_dir: str | os.PathLike | None,
    options: MatchOptions,
    log_dir: Path,
    *,
    port: int | None = None,
    timeout: float | None = None,
    nice: int = 10,
) -> Recorded:
    """Play one match of agent2d against itself on the real rcssserver (``RcssServer``); its
    ``match.rcg`` and ``match.rcl`` go to ``log_dir``."""
    root = find_hfo(hfo_dir)
    log_dir = Path(log_dir).resolve()
    log_dir.mkdir(parents=True, exist_ok=True)
    for name in ("match.rcg", "match.rcl"):
        (log_dir / name).unlink(missing_ok=True)
    if port is None:
        port = free_port_block(FIRST_PORT)
    if timeout is None:  # about 50 cycles/s on two loaded cores; four times that margin
        timeout = 120.0 + 0.08 * options.cycles * (1 + options.extra_halves)
    start = time.monotonic()
    with RcssServer(root, options, port, log_dir, nice=nice) as server:
        for team in TEAMS:
            for unum in range(1, 12):
                server.add_agent2d(team, unum)
        text = server.wait_over(timeout)
        wall = time.monotonic() - start
    version = next((line.strip() for line in text.splitlines() if line.startswith("rcssserver-")), "")
    return Recorded(log_dir / "match.rcg", log_dir / "match.rcl", server.command, version, wall, options, port)


def player_columns() -> list[tuple[str, int]]:
    """The 22 columns: left uniform numbers 1..11, then right."""
    return [(side, unum) for side in "lr" for unum in range(1, 12)]


def _referee_mode(message: str) -> str | None:
    """The play mode a command log's referee line sets, or None for the referee's other calls.
    ``Stadium::changePlayMode`` announces every mode by its name except ``goal_X``, which the touch
    referee announces as ``goal_X_N`` (``TouchRef::announceGoal``, N the side's new score) just before."""
    if message in PLAYMODE_NAMES and message:
        return message
    match = re.fullmatch(r"goal_([lr])_\d+", message)
    return f"goal_{match.group(1)}" if match else None


def golden_arrays(log: GameLog, rcl_path: Path, meta: dict) -> dict[str, np.ndarray]:
    """The golden file's arrays from a parsed game log and the command log."""
    commands = parse_rcl(rcl_path)
    rows = len(log.times)
    index = {name: k for k, name in enumerate(PLAYMODE_NAMES)}
    unknown = sorted({mode for _, mode in log.playmodes} - set(index))
    if unknown:
        raise ValueError(f"the game log has play modes rcssserver 15 does not name: {unknown}")
    modes = log.playmode_of_rows()
    # the whole sequence: the server starts in before_kick_off before its logs open, then the command
    # log's referee lines that are play modes (the others are the referee's audio: half_time, ...)
    changes = [(0, 0, "before_kick_off")] + [
        (cycle, stoppage, _referee_mode(message))
        for cycle, stoppage, message in commands.referee
        if _referee_mode(message) is not None
    ]
    shown = [mode for _, mode in log.playmodes]
    position = 0
    for mode in shown:  # the game log's modes must be the command log's, in order, less unshown ones
        while position < len(changes) and changes[position][2] != mode:
            position += 1
        if position == len(changes):
            raise ValueError(f"the game log's play mode {mode!r} is not in the command log's sequence")
        position += 1
    players = np.zeros((rows, 22, 5), np.float32)
    state = np.zeros((rows, 22), np.int32)
    counts = np.zeros((rows, 22, len(COUNT_NAMES)), np.int32)
    types = np.full((rows, 22), -1, np.int8)
    for column, (side, unum) in enumerate(player_columns()):
        track = log.players.get(f"{side}{unum}")
        if track is None:
            raise ValueError(f"the game log has no player {side}{unum}")
        players[:, column, 0:2] = track.position
        players[:, column, 2:4] = track.velocity
        players[:, column, 4] = track.body
        state[:, column] = track.state
        counts[:, column] = track.counts
        types[:, column] = track.type_id
    score = np.zeros((rows, 2), np.int16)
    team_names = ["", ""]
    for (_, left, right, goals_l, goals_r), row in zip(log.teams, log.team_rows, strict=True):
        score[row:] = goals_l, goals_r
        team_names = [left, right]
    mode_changes = np.array([[cycle, stoppage, index[mode]] for cycle, stoppage, mode in changes], np.int32)
    team_column = {team: k * 11 for k, team in enumerate(team_names)}
    moves = [c for c in commands.commands if c.name == "move" and c.team in team_column]
    unknown = sorted({c.team for c in commands.commands} - set(team_column))
    if unknown:
        raise ValueError(f"the command log names teams {unknown} that the game log does not")
    meta = dict(meta)
    meta["teams"] = team_names
    meta["server_param"] = log.server_param
    meta["player_param"] = log.player_param
    meta["player_types"] = log.player_types
    meta["referee"] = [list(entry) for entry in commands.referee]
    meta["messages"] = [[row, cycle, text] for (cycle, text), row in zip(log.messages, log.message_rows, strict=True)]
    return {
        "time": log.times.astype(np.int32),
        "playmode": np.array([index[mode] for mode in modes], np.int16),
        "playmode_names": np.array(PLAYMODE_NAMES),
        "mode_changes": mode_changes,
        "score": score,
        "ball": log.ball.astype(np.float32),
        "players": players,
        "player_type": types,
        "state": state,
        "counts": counts,
        "count_names": np.array(COUNT_NAMES),
        "move_time": np.array([[c.cycle, c.stoppage] for c in moves], np.int32).reshape(-1, 2),
        "move_player": np.array([team_column[c.team] + c.unum - 1 for c in moves], np.int16),
        "move_xy": np.array([c.numbers()[:2] for c in moves], np.float32).reshape(-1, 2),
        "meta": np.array(json.dumps(meta)),
    }


def build_golden(recorded: Recorded, out: Path) -> Path:
    """Write the golden file of a recorded match."""
    log = parse_rcg(recorded.rcg)
    meta = {
        "options": recorded.options.as_dict(),
        "command": [Path(recorded.command[0]).name, *recorded.command[1:]],
        "rcssserver": recorded.version,
        "players": "HFO's agent2d sample_player (bin/teams/base), formations-dt, goalie with -g",
        "recorded": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "wall_s": round(recorded.wall_s, 1),
    }
    # the log directory is a scratch path: keep the command line free of it
    meta["command"] = [arg if "_log_dir=" not in arg else arg.split("=")[0] + "=LOGDIR" for arg in meta["command"]]
    arrays = golden_arrays(log, recorded.rcl, meta)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, **arrays)
    return out


@dataclass
class Match:
    """A golden match file's arrays (see the module's docstring)."""

    time: np.ndarray
    playmode: np.ndarray
    playmode_names: list[str]
    mode_changes: np.ndarray
    score: np.ndarray
    ball: np.ndarray
    players: np.ndarray
    player_type: np.ndarray
    state: np.ndarray
    counts: np.ndarray
    count_names: list[str]
    move_time: np.ndarray
    move_player: np.ndarray
    move_xy: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def modes(self) -> list[str]:
        """Each show's play mode by name."""
        return [self.playmode_names[k] for k in self.playmode]

    def mode_sequence(self) -> list[tuple[int, int, str]]:
        """Every play mode the referee set, in order: (cycle, stoppage step, mode), from the initial
        ``before_kick_off`` on."""
        return [(int(cycle), int(stop), self.playmode_names[mode]) for cycle, stop, mode in self.mode_changes]

    def entries(self) -> Counter:
        """How many times each play mode was entered."""
        return Counter(mode for _, _, mode in self.mode_sequence())


def load_match(path: str | os.PathLike) -> Match:
    """Read a golden match file; a file missing an array is refused with its name."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no golden match file {path}")
    with np.load(path, allow_pickle=False) as data:
        missing = [name for name in Match.__dataclass_fields__ if name not in data.files]
        if missing:
            raise ValueError(f"{path} is not a golden match file: missing {', '.join(missing)}")
        return _match(data)


def match_from_logs(rcg: str | os.PathLike, rcl: str | os.PathLike, meta: dict | None = None) -> Match:
    """A match straight from its game and command logs (plain or ``.gz``), as its golden file would
    hold it; ``meta["options"]["half_time"]`` is taken from the log's ``server_param`` unless given."""
    log = parse_rcg(rcg)
    meta = dict(meta or {})
    options = dict(meta.get("options", {}))
    options.setdefault("half_time", int(log.server_param["half_time"]) * CYCLES_PER_SECOND)
    meta["options"] = options
    return _match(golden_arrays(log, Path(rcl), meta))


def _match(data) -> Match:
    values = {name: np.asarray(data[name]) for name in Match.__dataclass_fields__}
    values["playmode_names"] = [str(v) for v in values["playmode_names"]]
    values["count_names"] = [str(v) for v in values["count_names"]]
    values["meta"] = json.loads(str(values["meta"]))
    return Match(**values)


def summary(match: Match) -> str:
    lines = [f"{len(match.time)} shows, cycles {int(match.time[0])}..{int(match.time[-1])}"]
    teams = match.meta.get("teams", ["left", "right"])
    lines.append(f"final score: {teams[0]} {int(match.score[-1, 0])} - {int(match.score[-1, 1])} {teams[1]}")
    lines.append("play mode entries:")
    for mode, count in sorted(match.entries().items(), key=lambda item: (-item[1], item[0])):
        lines.append(f"  {mode:24s} {count}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m sim.reference.record_match", description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--out", default="tests/golden/matches", help="folder for match_N.npz")
    parser.add_argument("--matches", type=int, default=2)
    parser.add_argument("--first", type=int, default=1, help="N of the first file (match_N.npz)")
    parser.add_argument("--half-time", type=int, default=3000, help="cycles per half (a multiple of 10)")
    parser.add_argument("--halves", type=int, default=2)
    parser.add_argument("--extra-halves", type=int, default=0)
    parser.add_argument("--penalties", action="store_true", help="penalty shoot-outs after a draw")
    parser.add_argument("--seed", type=int, default=1, help="rcssserver's random_seed of the first match (+1 each)")
    parser.add_argument("--keep-logs", help="folder to keep each match's .rcg and .rcl in (match_N.rcg, ...)")
    parser.add_argument("--summary", metavar="FILE", help="print a golden match file's play modes and score")
    args = parser.parse_args(argv)
    if args.summary:
        print(summary(load_match(args.summary)))
        return
    if args.matches < 1:
        parser.error("--matches must be at least 1")
    try:
        base = MatchOptions(args.half_time, args.halves, args.extra_halves, args.penalties, args.seed)
    except ValueError as error:
        parser.error(str(error))
    out = Path(args.out)
    for k in range(args.matches):
        number = args.first + k
        options = MatchOptions(base.half_time, base.halves, base.extra_halves, base.penalties, base.seed + k)
        with tempfile.TemporaryDirectory(prefix="touchline-matchlog-") as logs:
            recorded = play_match(args.hfo_dir, options, Path(logs))
            if args.keep_logs:
                keep = Path(args.keep_logs)
                keep.mkdir(parents=True, exist_ok=True)
                shutil.copy(recorded.rcg, keep / f"match_{number}.rcg")
                shutil.copy(recorded.rcl, keep / f"match_{number}.rcl")
            print(f"match {number}: played in {recorded.wall_s:.1f} s", flush=True)
            path = build_golden(recorded, out / f"match_{number}.npz")
        rows = int(np.load(path)["time"].shape[0])
        print(
            f"{path}: {rows} shows in {recorded.wall_s:.1f} s ({options.cycles / recorded.wall_s:.1f} cycles/s), "
            f"{path.stat().st_size / 1e6:.2f} MB",
            flush=True,
        )
        print(summary(load_match(path)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
