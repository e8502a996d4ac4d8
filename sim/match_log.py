"""Full-match logs: every cycle of a match (``sim.match``), kept to replay it bit for bit and to draw it.

A full-match log is a compressed ``.npz`` (deflated at level 1, as ``sim.matchlog`` writes with
``compress=True``; the zip's CRC makes a damaged byte a refused file, not a different match). Its
``header`` entry is UTF-8 JSON::

    {"format": "touchline-fullmatch", "schema_version": 1, "writer": {"touchline": ..., "rerun_sdk": ...},
     "teams": [left name, right name], "counts": [left, right], "goalies": bool, "seed": ...,
     "deterministic": bool, "fullstate": bool, "rules": {MatchRules fields}, "server": {ServerParams fields},
     "cycles": ..., "score": [left, right], "invalid": [left, right], "seconds": wall time of the play,
     "calls": [[row, time, stoppage, mode, ball x, ball y], ...], "messages": [[row, time, text], ...],
     "state_digest": sha256 hex}

and these arrays (``n`` players, ``cycles`` server cycles; row ``r`` of a state array is the state
after ``r`` cycles, row 0 the placement before the first; a call or message made in cycle ``r - 1``
(or by a move before it) is tagged with row ``r``):

- ``commands`` (cycles, n, 3) float64: the server command each player sent each cycle (after
  ``sim.actions.sanitize``: what ``Match.step`` was given);
- ``move_at`` (moves, 2) int64 and ``moves`` (moves, 2) float64: each ``move`` command as
  ``[cycle, seat]`` (it came before that cycle's step) and the ``x, y`` it asked for, in order;
- ``ball`` (cycles + 1, 4) float32: x, y, vx, vy; ``players`` (cycles + 1, n, 4) float32;
  ``body`` and ``stamina`` (cycles + 1, n) float32;
- ``mode`` (cycles + 1,) uint8 (``sim.match.PlayMode``), ``time`` and ``stoppage`` (cycles + 1,)
  int32, ``score`` (cycles + 1, 2) int16, ``catcher`` (cycles + 1,) int8 (the goalie holding the
  ball, -1 for none).

``state_digest`` is a SHA-256 over the float64 state after every cycle (positions, velocities,
bodies, stamina, effort, recovery, mode, clock, stoppage, score, catcher). ``resimulate(log)`` feeds
the commands and moves to a fresh ``Match`` with the log's seed and rules and must give the same
digest, arrays, calls and messages (``compare``); the players' perception (``MatchGame``) draws from
its own seeded hashes and decides nothing the server does, so it is not needed to re-simulate.

``MatchRecorder`` records a ``Match`` by taking its two command entry points (``step`` and
``move``): a bare ``Match`` driven by any loop, or the one inside a ``MatchGame``.
``play_logged_match`` plays a match as ``sim.match_game.play_match`` does (the same calls, in the
same order) and returns its record and its log.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.match import Match, MatchRules
from sim.match_game import MatchGame, MatchRecord, Team, play_match
from sim.matchlog import COMPRESS_LEVEL, _package_version
from sim.params import ConfigError, ServerParams

FORMAT = "touchline-fullmatch"
SCHEMA_VERSION = 1
STATES = ("ball", "players", "body", "stamina", "mode", "time", "stoppage", "score", "catcher")
ARRAYS = ("commands", "move_at", "moves", *STATES)
HEADER_KEYS = (
    "teams",
    "counts",
    "goalies",
    "seed",
    "deterministic",
    "rules",
    "server",
    "cycles",
    "score",
    "calls",
    "messages",
    "state_digest",
)


@dataclass
class FullMatchLog:
    """A full match as played: its header (see the module's doc) and arrays."""

    header: dict
    arrays: dict[str, np.ndarray] = field(repr=False)

    @property
    def cycles(self) -> int:
        return self.header["cycles"]

    @property
    def counts(self) -> tuple[int, int]:
        return tuple(self.header["counts"])

    @property
    def teams(self) -> tuple[str, str]:
        return tuple(self.header["teams"])

    @property
    def score(self) -> tuple[int, int]:
        return tuple(self.header["score"])

    @property
    def rules(self) -> MatchRules:
        return MatchRules(**self.header["rules"])

    @property
    def params(self) -> ServerParams:
        return ServerParams(**self.header["server"])


class MatchRecorder:
    """Records a ``Match``: every ``move`` and ``step`` it is given, and its state after each cycle.

    It replaces the match's ``step`` and ``move`` with recording ones (the match's own run inside:
    nothing it does changes) so whatever drives the match, a ``MatchGame`` or a bare loop, is
    recorded. The float64 state rows go to one preallocated array (grown by doubling) and are
    digested once, by ``finish``."""

    def __init__(
        self, match: Match, *, teams: tuple[str, str] = ("left", "right"), seed: int = 0, fullstate: bool = False
    ):
        self.match, self.teams, self.seed, self.fullstate = match, tuple(teams), seed, fullstate
        self.players = match.num_players
        rows = match.rules.maximum_time + 1000
        width = 4 * (self.players + 1) + 4 * self.players + 6  # see _row
        self.states = np.empty((rows, width))
        self.commands = np.empty((rows, self.players, 3))
        self.move_at: list[tuple[int, int]] = []
        self.moves: list[tuple[float, float]] = []
        self.calls: list[list] = []
        self.messages: list[list] = []
        self.cycles = 0
        self._seen_calls, self._seen_messages = len(match.calls), len(match.messages)
        self._step, self._move = match.step, match.move
        match.step, match.move = self.step, self.move
        self._row(0)

    def _row(self, row: int) -> None:
        if row == len(self.states):
            self.states = np.concatenate((self.states, np.empty_like(self.states)))
            self.commands = np.concatenate((self.commands, np.empty_like(self.commands)))
        match, world = self.match, self.match.world
        catcher = -1 if match.ball_catcher is None else match.ball_catcher
        scalars = (float(match.mode), match.time, match.stoppage, match.score[0], match.score[1], catcher)
        np.concatenate(
            (
                world.position.reshape(-1),
                world.velocity.reshape(-1),
                world.body_angle,
                world.stamina,
                world.effort,
                world.recovery,
                scalars,
            ),
            out=self.states[row],
        )
        calls, messages = match.calls, match.messages
        for call in calls[self._seen_calls :]:
            self.calls.append([row, call.time, call.stoppage, call.mode.log_name, call.ball[0], call.ball[1]])
        for at, text in messages[self._seen_messages :]:
            self.messages.append([row, at, text])
        self._seen_calls, self._seen_messages = len(calls), len(messages)

    def move(self, seat: int, x: float, y: float) -> bool:
        self.move_at.append((self.cycles, int(seat)))
        self.moves.append((float(x), float(y)))
        return self._move(seat, x, y)

    def step(self, commands) -> None:
        commands = np.array(commands, dtype=np.float64)
        self.commands[self.cycles] = commands
        self._step(commands)
        self.cycles += 1
        self._row(self.cycles)

    def finish(self, *, invalid: tuple[int, int] = (0, 0), seconds: float = 0.0) -> FullMatchLog:
        """The log of what was recorded (the recorder may go on recording afterwards)."""
        match, n, rows = self.match, self.players, self.cycles + 1
        states = self.states[:rows]
        bodies = n + 1
        position = states[:, : 2 * bodies].reshape(rows, bodies, 2)
        velocity = states[:, 2 * bodies : 4 * bodies].reshape(rows, bodies, 2)
        body, stamina = (states[:, 4 * bodies + k * n : 4 * bodies + (k + 1) * n] for k in range(2))
        scalars = states[:, -6:]
        arrays = {
            "commands": self.commands[: self.cycles].copy(),
            "move_at": np.array(self.move_at, dtype=np.int64).reshape(-1, 2),
            "moves": np.array(self.moves, dtype=np.float64).reshape(-1, 2),
            "ball": np.concatenate((position[:, 0], velocity[:, 0]), axis=1).astype(np.float32),
            "players": np.concatenate((position[:, 1:], velocity[:, 1:]), axis=2).astype(np.float32),
            "body": body.astype(np.float32),
            "stamina": stamina.astype(np.float32),
            "mode": scalars[:, 0].astype(np.uint8),
            "time": scalars[:, 1].astype(np.int32),
            "stoppage": scalars[:, 2].astype(np.int32),
            "score": scalars[:, 3:5].astype(np.int16),
            "catcher": scalars[:, 5].astype(np.int8),
        }
        header = {
            "format": FORMAT,
            "schema_version": SCHEMA_VERSION,
            "writer": {"touchline": _package_version("touchline"), "rerun_sdk": _package_version("rerun-sdk")},
            "teams": list(self.teams),
            "counts": list(match.counts),
            "goalies": bool(match.goalie_flags.any()),
            "seed": self.seed,
            "deterministic": bool(match.deterministic),
            "fullstate": bool(self.fullstate),
            "rules": dataclasses.asdict(match.rules),
            "server": dataclasses.asdict(match.params),
            "cycles": self.cycles,
            "score": [int(match.score[0]), int(match.score[1])],
            "invalid": [int(invalid[0]), int(invalid[1])],
            "seconds": round(seconds, 3),
            "calls": [list(c) for c in self.calls],
            "messages": [list(m) for m in self.messages],
            "state_digest": hashlib.sha256(states).hexdigest(),
        }
        return FullMatchLog(header, arrays)


def play_logged_match(
    left: Team,
    right: Team,
    *,
    rules: MatchRules | None = None,
    seed: int = 0,
    players: tuple[int, int] = (11, 11),
    deterministic: bool = False,
    fullstate: bool = False,
    max_cycles: int | None = None,
) -> tuple[MatchRecord, FullMatchLog]:
    """``sim.match_game.play_match`` with the match recorded (its ``on_start`` attaches the
    recorder): the same match for the same seed; returns its record and its log."""
    names = (getattr(left, "name", type(left).__name__), getattr(right, "name", type(right).__name__))
    recorders = []

    def attach(game: MatchGame) -> None:
        recorders.append(MatchRecorder(game.match, teams=names, seed=seed, fullstate=fullstate))

    record = play_match(
        left,
        right,
        rules=rules,
        seed=seed,
        players=players,
        deterministic=deterministic,
        fullstate=fullstate,
        max_cycles=max_cycles,
        on_start=attach,
    )
    return record, recorders[0].finish(invalid=record.invalid, seconds=record.seconds)


def resimulate(log: FullMatchLog) -> FullMatchLog:
    """The log's commands and moves played again on a fresh ``Match`` with its seed, rules and
    server parameters: a new log, which ``compare`` finds equal to the first when the match
    replays bit for bit."""
    header, arrays = log.header, log.arrays
    match = Match(
        *header["counts"],
        log.rules,
        log.params,
        goalies=header["goalies"],
        seed=header["seed"],
        deterministic=header["deterministic"],
    )
    recorder = MatchRecorder(match, teams=log.teams, seed=header["seed"], fullstate=header.get("fullstate", False))
    move_at, moves = arrays["move_at"], arrays["moves"]
    pending, count = 0, len(move_at)
    for cycle, commands in enumerate(arrays["commands"]):
        while pending < count and move_at[pending, 0] == cycle:
            match.move(int(move_at[pending, 1]), float(moves[pending, 0]), float(moves[pending, 1]))
            pending += 1
        match.step(commands)
    while pending < count:
        match.move(int(move_at[pending, 1]), float(moves[pending, 0]), float(moves[pending, 1]))
        pending += 1
    return recorder.finish(invalid=tuple(header.get("invalid", (0, 0))), seconds=0.0)


def compare(log: FullMatchLog, other: FullMatchLog) -> list[str]:
    """What differs between two logs of the same match (nothing: they are the same bit for bit)."""
    problems = []
    if log.cycles != other.cycles:
        problems.append(f"{other.cycles} cycles, the log has {log.cycles}")
    if log.score != other.score:
        problems.append(f"score {other.score[0]}:{other.score[1]}, the log has {log.score[0]}:{log.score[1]}")
    if log.header["state_digest"] != other.header["state_digest"]:
        problems.append("state digest differs")
    for name in ARRAYS:
        a, b = log.arrays[name], other.arrays[name]
        if a.shape != b.shape or a.tobytes() != b.tobytes():
            rows = [] if a.shape != b.shape else np.flatnonzero((a != b).reshape(len(a), -1).any(axis=1))
            where = f" from row {int(rows[0])}" if len(rows) else f" (shape {b.shape}, the log's {a.shape})"
            problems.append(f"{name} differs{where}")
    for key in ("calls", "messages"):
        if log.header[key] != other.header[key]:
            problems.append(f"{key} differ")
    return problems


def check(log: FullMatchLog) -> list[str]:
    """Re-simulate a log and compare: the differences, none when it replays bit for bit."""
    return compare(log, resimulate(log))


# -- files ------------------------------------------------------------------------------------------
def write(path: str | Path, log: FullMatchLog) -> Path:
    """Write a full-match log atomically (a temporary file, then a rename), deflated at level 1."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {**log.arrays, "header": np.frombuffer(json.dumps(log.header).encode(), dtype=np.uint8)}
    temporary = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED, compresslevel=COMPRESS_LEVEL) as archive:
            for name, array in arrays.items():
                with archive.open(f"{name}.npy", "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    return path


def _header(archive, path: Path) -> dict:
    try:
        header = json.loads(archive["header"].tobytes().decode())
    except KeyError:
        raise ConfigError(f"{path}: not a Touchline match log (no header)") from None
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, zlib.error) as error:
        raise ConfigError(f"{path}: damaged match log: its header cannot be read ({error})") from error
    if not isinstance(header, dict):
        raise ConfigError(f"{path}: damaged match log: its header is not a JSON object")
    return header


def _open(path: Path):
    try:
        return np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such match log") from None
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise ConfigError(f"{path}: not a Touchline match log (not an .npz: {error})") from error


def log_format(path: str | Path) -> str | None:
    """The ``format`` a match-log file's header names (``touchline-fullmatch`` for a full match,
    ``touchline-matchlog`` for HFO trials), or None when it has none; refuses a file that is not an
    ``.npz``."""
    path = Path(path)
    with _open(path) as archive:
        return _header(archive, path).get("format")


def read(path: str | Path) -> FullMatchLog:
    """A full-match log read back and checked: refused with the problem named when it is not one,
    is of an unknown version, or is damaged (a bad CRC, a missing array, shapes that disagree with
    its header)."""
    path = Path(path)
    with _open(path) as archive:
        header = _header(archive, path)
        found = header.get("format")
        if found != FORMAT:
            what = "HFO trials (touchline-matchlog), not a full match" if found == "touchline-matchlog" else found
            raise ConfigError(f"{path}: not a full-match log (format {what!r})")
        version = header.get("schema_version")
        if version != SCHEMA_VERSION:
            raise ConfigError(f"{path}: full-match log schema version {version}; this Touchline reads {SCHEMA_VERSION}")
        missing = [key for key in HEADER_KEYS if key not in header]
        if missing:
            raise ConfigError(f"{path}: damaged match log: its header lacks {', '.join(missing)}")
        arrays = {}
        for name in ARRAYS:
            try:
                arrays[name] = archive[name]
            except KeyError:
                raise ConfigError(f"{path}: damaged match log: no {name!r} array") from None
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as error:
                raise ConfigError(f"{path}: damaged match log: its {name!r} array cannot be read ({error})") from error
    problems = _shape_problems(header, arrays)
    if problems:
        raise ConfigError(f"{path}: damaged match log: " + "; ".join(problems))
    return FullMatchLog(header, arrays)


def _shape_problems(header: dict, arrays: dict[str, np.ndarray]) -> list[str]:
    try:
        cycles, n = int(header["cycles"]), int(sum(header["counts"]))
    except (TypeError, ValueError):
        return ["its header's cycles or counts are not numbers"]
    rows = cycles + 1
    expected = {
        "commands": (cycles, n, 3),
        "ball": (rows, 4),
        "players": (rows, n, 4),
        "body": (rows, n),
        "stamina": (rows, n),
        "mode": (rows,),
        "time": (rows,),
        "stoppage": (rows,),
        "score": (rows, 2),
        "catcher": (rows,),
    }
    problems = [
        f"{name} has shape {arrays[name].shape}, the header's {cycles} cycles of {n} players need {shape}"
        for name, shape in expected.items()
        if arrays[name].shape != shape
    ]
    move_at, moves = arrays["move_at"], arrays["moves"]
    if move_at.ndim != 2 or move_at.shape[1:] != (2,) or moves.shape != move_at.shape:
        problems.append(f"move_at {move_at.shape} and moves {moves.shape} are not two (moves, 2) arrays")
    elif len(move_at) and (
        np.any(np.diff(move_at[:, 0]) < 0) or move_at[:, 0].min() < 0 or move_at[:, 0].max() > cycles
    ):
        problems.append("move_at's cycles are not in order within the match")
    elif len(move_at) and (move_at[:, 1].min() < 0 or move_at[:, 1].max() >= n):
        problems.append(f"move_at names a seat outside 0..{n - 1}")
    if not problems and arrays["score"][-1].tolist() != list(header["score"]):
        problems.append(f"the last score row {arrays['score'][-1].tolist()} is not the header's {header['score']}")
    return problems


__all__ = [
    "ARRAYS",
    "FORMAT",
    "SCHEMA_VERSION",
    "FullMatchLog",
    "MatchRecorder",
    "check",
    "compare",
    "log_format",
    "play_logged_match",
    "read",
    "resimulate",
    "write",
]
