"""rcssserver's game log (``.rcg``): every object's state at the end of every cycle.

The format is the one rcssserver 15 writes by default, ``game_log_version`` 5 (``ULG5``): text, one
s-expression per line (rcssserver ``src/dispsender.cpp`` ``DispSenderLoggerV4::sendShow``, the same
writer serves versions 4 and 5; fields in ``src/serializermonitor.cpp``
``SerializerMonitorStdv3/v4``):

- ``(server_param (name value)...)``, ``(player_param ...)``, ``(player_type (id N)...)`` once;
- ``(playmode T mode)`` and ``(team T left right score_l score_r)`` when they change;
- ``(show T ((b) x y vx vy) ((side unum) type state x y vx vy body neck [arm_x arm_y] (v h|l width)
  (s stamina effort recovery [capacity]) [(f side unum)] (c kick dash turn catch move turn_neck
  change_view say tackle pointto attentionto)) ...)`` once a cycle, after the cycle's movement and the
  referees (``Stadium::step``: ``incMovableObjects``, collisions, referees' ``analyse``, stamina,
  then ``sendDisp``);
- ``(msg T board "text")``.

Positions and velocities are rounded to 0.0001, angles (degrees) to 0.001. A player whose ``state``
is 0 is disabled (HFO's unused players, parked off the pitch). Binary logs (versions 1 to 3) are
refused with a message.
"""

from __future__ import annotations

import gzip
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: rcssserver's player state bits (``src/types.h``); a show's ``state`` is their OR
STATE_BITS = {
    "stand": 0x1,
    "kick": 0x2,
    "kick_fault": 0x4,
    "goalie": 0x8,
    "catch": 0x10,
    "catch_fault": 0x20,
    "ball_to_player": 0x40,
    "player_to_ball": 0x80,
    "discard": 0x100,
    "lost": 0x200,
    "ball_collide": 0x400,
    "player_collide": 0x800,
    "tackle": 0x1000,
    "tackle_fault": 0x2000,
    "back_pass": 0x4000,
    "free_kick_fault": 0x8000,
    "post_collide": 0x10000,
    "foul_charged": 0x20000,
    "yellow_card": 0x40000,
    "red_card": 0x80000,
}

_BALL = re.compile(r"\(\(b\) (\S+) (\S+) (\S+) (\S+)\)")
_PLAYER = re.compile(
    r"\(\(([lr]) (\d+)\) (\S+) (\S+) ([^(]*)\(v [hl] (\S+)\) \(s ([^)]*)\)(?: \(f [lr] \d+\))? \(c ([^)]*)\)\)"
)
_PARAM = re.compile(r"\((\w+) ([^()]*)\)")


class RCGError(ValueError):
    """A file that is not a text game log this parser can read; the message names the problem."""


@dataclass
class PlayerTrack:
    """One player over every show of a log (rows align with ``GameLog.times``)."""

    side: str  #: "l" or "r"
    unum: int
    type_id: np.ndarray  #: (T,) heterogeneous player type
    state: np.ndarray  #: (T,) state bits, 0 when disabled
    position: np.ndarray  #: (T, 2)
    velocity: np.ndarray  #: (T, 2)
    body: np.ndarray  #: (T,) degrees
    neck: np.ndarray  #: (T,) degrees, relative to the body
    view_width: np.ndarray  #: (T,) degrees of the view cone (60 narrow, 120 normal, 180 wide with synch see)
    stamina: np.ndarray  #: (T, 4): stamina, effort, recovery, capacity (nan before version 4)
    counts: np.ndarray  #: (T, 11) command counters

    @property
    def name(self) -> str:
        return f"{self.side}{self.unum}"

    @property
    def enabled(self) -> np.ndarray:
        return self.state != 0


@dataclass
class GameLog:
    """A parsed ``.rcg``."""

    version: int
    times: np.ndarray  #: (T,) the cycle of each show
    ball: np.ndarray  #: (T, 4): x, y, vx, vy
    players: dict[str, PlayerTrack]  #: by name, "l11", "r1", ...
    playmodes: list[tuple[int, str]]  #: (cycle, mode) in file order
    teams: list[tuple[int, str, str, int, int]]
    server_param: dict[str, str] = field(default_factory=dict)
    player_param: dict[str, str] = field(default_factory=dict)
    player_types: list[dict[str, str]] = field(default_factory=list)
    messages: list[tuple[int, str]] = field(default_factory=list)
    #: for each entry of ``playmodes``, ``teams`` and ``messages``: the row of the first show written
    #: after it in the file (``len(times)`` when none follows). Shows repeat a cycle while time is
    #: stopped, so the file's order, not the cycle, says which shows a play mode covers.
    playmode_rows: list[int] = field(default_factory=list)
    team_rows: list[int] = field(default_factory=list)
    message_rows: list[int] = field(default_factory=list)

    def index(self, cycle: int) -> int:
        """The row of the (last) show of ``cycle``; ``KeyError`` if the log has none."""
        rows = np.flatnonzero(self.times == cycle)
        if rows.size == 0:
            raise KeyError(f"the game log has no show for cycle {cycle}")
        return int(rows[-1])

    def enabled_players(self, row: int = -1) -> list[PlayerTrack]:
        """The players on the pitch at a show: offense (left) first, each side by uniform number."""
        tracks = [t for t in self.players.values() if t.state[row] != 0]
        return sorted(tracks, key=lambda t: (t.side != "l", t.unum))

    def playmode_at(self, cycle: int) -> str:
        """The play mode in force at the end of ``cycle``."""
        mode = "before_kick_off"
        for time, name in self.playmodes:
            if time <= cycle:
                mode = name
        return mode

    def playmode_of_rows(self) -> list[str]:
        """Each show's play mode: the last ``(playmode ...)`` line written before it in the file (the
        mode in force at the end of the show's step; one line can name several repeated cycles)."""
        modes, mode, entry = [], "before_kick_off", 0
        for row in range(len(self.times)):
            while entry < len(self.playmodes) and self.playmode_rows[entry] <= row:
                mode = self.playmodes[entry][1]
                entry += 1
            modes.append(mode)
        return modes

    def param(self, name: str) -> float:
        return float(self.server_param[name])


def _params(line: str) -> dict[str, str]:
    return {key: value.strip().strip('"') for key, value in _PARAM.findall(line)}


def read_log_text(path: str | Path) -> str:
    """A log file's text; ``.gz`` files (rcssserver's ``game_log_compression``) are decompressed."""
    path = Path(path)
    if path.suffix == ".gz":
        with gzip.open(path, "rt", errors="replace") as handle:
            return handle.read()
    return path.read_text(errors="replace")


def parse_rcg(path: str | Path) -> GameLog:
    """Parse a text game log file (``ULG4``/``ULG5``, plain or ``.gz``)."""
    return parse_rcg_text(read_log_text(path))


def parse_rcg_text(text: str) -> GameLog:
    """Parse the text of a game log."""
    lines = text.splitlines()
    if not lines or not lines[0].startswith("ULG"):
        raise RCGError("not an rcssserver text game log (the first line is not ULG<version>)")
    try:
        version = int(lines[0][3:].strip())
    except ValueError as error:
        raise RCGError(f"unreadable game log header {lines[0][:20]!r}") from error
    if version < 4:
        raise RCGError(f"game log version {version} is binary; rcssserver writes text from version 4 on")
    times: list[int] = []
    balls: list[list[float]] = []
    rows: dict[str, dict[str, list]] = {}
    playmodes: list[tuple[int, str]] = []
    teams: list[tuple[int, str, str, int, int]] = []
    messages: list[tuple[int, str]] = []
    log = GameLog(version, np.zeros(0, int), np.zeros((0, 4)), {}, playmodes, teams)
    for number, line in enumerate(lines[1:], start=2):
        if line.startswith("(show "):
            head = line[6 : line.index(" ", 6)]
            cycle = int(head)
            ball = _BALL.search(line)
            if ball is None:
                raise RCGError(f"line {number}: a show without a ball")
            row = len(times)
            times.append(cycle)
            balls.append([float(v) for v in ball.groups()])
            for match in _PLAYER.finditer(line):
                side, unum, type_id, state, motion, width, stamina, counts = match.groups()
                values = [float(v) for v in motion.split()]
                stamina_values = [float(v) for v in stamina.split()] + [np.nan] * 4
                name = f"{side}{unum}"
                track = rows.setdefault(name, {"side": side, "unum": int(unum), "rows": []})
                track["rows"].append(
                    (
                        row,
                        int(type_id),
                        int(state, 16),
                        values[:6] + [float(width)],
                        stamina_values[:4],
                        [int(v) for v in counts.split()][:11],
                    )
                )
        elif line.startswith("(playmode "):
            _, cycle, mode = line.strip("()").split(maxsplit=2)
            playmodes.append((int(cycle), mode.strip()))
            log.playmode_rows.append(len(times))
        elif line.startswith("(team "):
            parts = line.strip("()").split()
            teams.append((int(parts[1]), parts[2], parts[3], int(parts[4]), int(parts[5])))
            log.team_rows.append(len(times))
        elif line.startswith("(msg "):
            cycle = int(line[5 : line.index(" ", 5)])
            messages.append((cycle, line[line.index('"') + 1 : line.rindex('"')] if '"' in line else ""))
            log.message_rows.append(len(times))
        elif line.startswith("(server_param "):
            log.server_param = _params(line)
        elif line.startswith("(player_param "):
            log.player_param = _params(line)
        elif line.startswith("(player_type "):
            log.player_types.append(_params(line))
    count = len(times)
    log.times = np.array(times, dtype=np.int64)
    log.ball = np.array(balls, dtype=np.float64).reshape(count, 4)
    for name, track in rows.items():
        state = np.zeros(count, dtype=np.int64)
        type_id = np.full(count, -1, dtype=np.int64)
        motion = np.full((count, 7), np.nan)
        stamina = np.full((count, 4), np.nan)
        counts = np.zeros((count, 11), dtype=np.int64)
        for row, kind, bits, values, stamina_values, counters in track["rows"]:
            type_id[row], state[row], motion[row], stamina[row] = kind, bits, values, stamina_values
            counts[row, : len(counters)] = counters
        log.players[name] = PlayerTrack(
            side=track["side"],
            unum=track["unum"],
            type_id=type_id,
            state=state,
            position=motion[:, 0:2],
            velocity=motion[:, 2:4],
            body=motion[:, 4],
            neck=motion[:, 5],
            view_width=motion[:, 6],
            stamina=stamina,
            counts=counts,
        )
    log.messages = messages
    return log
