"""Golden traces: what rcssserver did, small enough to commit, for Touchline's engine to be held to.

Two kinds of file, both ``.npz`` (numpy's compressed archive; ``load`` reads them without pickle),
each with a ``meta`` entry holding a JSON document (``kind``, ``name``, ``description``, HFO's options,
the players, the trial's log line, referee calls per cycle):

- ``Trace`` (``kind`` "trace"): one trial, cycle by cycle. Row 0 is the initial state (the show of
  the trial's first cycle in the game log); ``commands[k]`` are the body commands each player sent
  during cycle ``cycles[k]`` (from the command log), which the server executed into row ``k + 1``.
  So Touchline's ``World`` set to row 0 and stepped with ``commands[0..k]`` should reach row ``k + 1``.
  Commands are in Touchline's ``Action`` encoding with the server's meaning: TURN's direction is the
  moment the server got (after librcsc's conversion of HFO's TURN), CATCH's direction is the one
  librcsc sent; a cycle without a body command is NOOP. ``requested`` has what each agent seat asked
  HFO's API for (NaN rows: cycles the API played by itself, and npc seats).
- ``Placements`` (``kind`` "placements"): the ball's and players' positions at the start of many
  trials, from the game log, with HFO's seed.

Positions and velocities come rounded to 0.0001 (the game log's precision), angles to 0.001 degree.
Neck angles are left out: librcsc turns an agent's neck by itself, and when depends on timing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.actions import ActionType
from sim.reference.rcg import GameLog
from sim.reference.rcl import Command, CommandLog

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "tests" / "golden"
FORMAT = 1


class GoldenError(ValueError):
    """A golden file that cannot be read; the message names the file and the problem."""


def command_action(command: Command | None) -> tuple[float, float, float]:
    """A server body command as a Touchline action triple ``(type, power, direction)``."""
    if command is None:
        return (float(ActionType.NOOP), 0.0, 0.0)
    numbers = command.numbers() + (0.0, 0.0)
    if command.name == "dash":
        return (float(ActionType.DASH), numbers[0], numbers[1])
    if command.name == "turn":
        return (float(ActionType.TURN), 0.0, numbers[0])
    if command.name == "kick":
        return (float(ActionType.KICK), numbers[0], numbers[1])
    if command.name == "tackle":
        return (float(ActionType.TACKLE), 0.0, numbers[0])
    if command.name == "catch":
        return (float(ActionType.CATCH), 0.0, numbers[0])
    return (float(ActionType.NOOP), 0.0, 0.0)  # move: only before kick-off or after a catch


@dataclass
class Trace:
    """One trial as the server played it; see the module docstring for the layout."""

    meta: dict
    cycles: np.ndarray  #: (N + 1,)
    ball: np.ndarray  #: (N + 1, 4): x, y, vx, vy
    players: np.ndarray  #: (N + 1, P, 4)
    body: np.ndarray  #: (N + 1, P) degrees
    stamina: np.ndarray  #: (N + 1, P, 4): stamina, effort, recovery, capacity
    state: np.ndarray  #: (N + 1, P) rcssserver state bits
    commands: np.ndarray  #: (N, P, 3)
    requested: np.ndarray  #: (N, P, 3), NaN where the seat did not ask

    @property
    def name(self) -> str:
        return self.meta["name"]

    @property
    def steps(self) -> int:
        return len(self.cycles) - 1

    @property
    def player_names(self) -> list[str]:
        return [p["name"] for p in self.meta["players"]]

    @property
    def goalies(self) -> tuple[bool, ...]:
        return tuple(bool(p["goalie"]) for p in self.meta["players"])

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "cycles": self.cycles,
            "ball": self.ball,
            "players": self.players,
            "body": self.body,
            "stamina": self.stamina,
            "state": self.state,
            "commands": self.commands,
            "requested": self.requested,
        }


@dataclass
class Placements:
    """Trial starts: ``ball`` (K, 2), ``players`` (K, P, 2) and ``body`` (K, P) at each ``start``."""

    meta: dict
    trial: np.ndarray
    start: np.ndarray
    ball: np.ndarray
    players: np.ndarray
    body: np.ndarray = field(repr=False)

    @property
    def name(self) -> str:
        return self.meta["name"]

    def arrays(self) -> dict[str, np.ndarray]:
        return {"trial": self.trial, "start": self.start, "ball": self.ball, "players": self.players, "body": self.body}


_FIELDS = {
    "trace": ("cycles", "ball", "players", "body", "stamina", "state", "commands", "requested"),
    "placements": ("trial", "start", "ball", "players", "body"),
}


def save(item: Trace | Placements, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = dict(item.meta, format=FORMAT)
    np.savez_compressed(path, meta=np.array(json.dumps(meta, sort_keys=True)), **item.arrays())
    return path


def load(path: str | Path) -> Trace | Placements:
    """A golden file (``Trace`` or ``Placements``, by its ``kind``)."""
    path = Path(path)
    if not path.is_file():
        raise GoldenError(f"{path}: no such golden file")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            kind = meta.get("kind")
            if kind not in _FIELDS:
                raise GoldenError(f"{path}: unknown golden kind {kind!r}")
            missing = [name for name in _FIELDS[kind] if name not in data]
            if missing:
                raise GoldenError(f"{path}: missing {', '.join(missing)}")
            arrays = {name: data[name] for name in _FIELDS[kind]}
    except (OSError, ValueError, KeyError) as error:
        if isinstance(error, GoldenError):
            raise
        raise GoldenError(f"{path}: not a golden file ({error})") from error
    if meta.get("format") != FORMAT:
        raise GoldenError(f"{path}: golden format {meta.get('format')}, this code reads {FORMAT}")
    return Trace(meta, **arrays) if kind == "trace" else Placements(meta, **arrays)


def load_all(directory: str | Path = GOLDEN_DIR, kind: str | None = None) -> list[Trace | Placements]:
    items = [load(path) for path in sorted(Path(directory).glob("*.npz"))]
    return [item for item in items if kind is None or item.meta["kind"] == kind]


# -- building from the server's logs ---------------------------------------------------------------
def build_trace(
    name: str,
    description: str,
    game: GameLog,
    commands: CommandLog,
    players: list[dict],
    first: int,
    last: int,
    *,
    requested: np.ndarray | None = None,
    first_request: int | None = None,
    extra: dict | None = None,
) -> Trace:
    """The trace of cycles ``first .. last`` (inclusive: ``last - first`` steps). ``players`` lists
    the players in Touchline seat order (dicts with ``name`` like ``l11``, ``team``, ``unum``,
    ``goalie``, ``agent``, ``agent_index``); ``requested`` (steps, agents, 3) starts at cycle
    ``first_request``."""
    first_row, last_row = game.index(first), game.index(last)
    rows = np.arange(first_row, last_row + 1)
    if not np.array_equal(np.diff(game.times[rows]), np.ones(len(rows) - 1, dtype=np.int64)):
        raise GoldenError(f"{name}: the game log's shows {first}..{last} are not one per cycle")
    tracks = [game.players[p["name"]] for p in players]
    cycles = game.times[rows]
    team_names = {"offense": _team_name(game, "l"), "defense": _team_name(game, "r")}
    table = np.zeros((len(rows) - 1, len(players), 3))
    for j, player in enumerate(players):
        sent = commands.body_commands(team_names[player["team"]], int(player["unum"]))
        for k, cycle in enumerate(cycles[:-1]):
            table[k, j] = command_action(sent.get(int(cycle)))
    asked = np.full((len(rows) - 1, len(players), 3), np.nan)
    if requested is not None and first_request is None:
        first_request = _align(requested, table, players, int(cycles[0]))
    if requested is not None:
        for step in range(requested.shape[0]):
            k = first_request + step - int(cycles[0])
            if 0 <= k < len(rows) - 1:
                for j, player in enumerate(players):
                    if player.get("agent_index") is not None:
                        asked[k, j] = requested[step, player["agent_index"]]
    referee = [commands.referee_at(int(cycle)) for cycle in cycles]
    meta = {
        "kind": "trace",
        "name": name,
        "description": description,
        "players": players,
        "first_cycle": int(cycles[0]),
        "last_cycle": int(cycles[-1]),
        "referee": referee,
        "playmodes": [[int(t), m] for t, m in game.playmodes if cycles[0] <= t <= cycles[-1]],
    }
    meta.update(extra or {})
    return Trace(
        meta=meta,
        cycles=cycles.copy(),
        ball=game.ball[rows].copy(),
        players=np.stack([np.concatenate([t.position[rows], t.velocity[rows]], axis=1) for t in tracks], axis=1),
        body=np.stack([t.body[rows] for t in tracks], axis=1),
        stamina=np.stack([t.stamina[rows] for t in tracks], axis=1),
        state=np.stack([t.state[rows] for t in tracks], axis=1),
        commands=table,
        requested=asked,
    )


def _align(requested: np.ndarray, table: np.ndarray, players: list[dict], first_cycle: int) -> int:
    """The cycle of an agent's first request: the one of ``first_cycle - 1 .. first_cycle + 2`` under
    which the most requested DASH and KICK match the server's commands of the same kind."""
    agents = [(j, p["agent_index"]) for j, p in enumerate(players) if p.get("agent_index") is not None]

    def score(start: int) -> int:
        hits = 0
        for step in range(requested.shape[0]):
            k = start + step - first_cycle
            if not 0 <= k < table.shape[0]:
                continue
            for j, a in agents:
                kind = int(requested[step, a, 0])
                if kind in (ActionType.DASH, ActionType.KICK):
                    hits += 1 if int(table[k, j, 0]) == kind else -1
        return hits

    return max(range(first_cycle - 1, first_cycle + 3), key=score)


def _team_name(game: GameLog, side: str) -> str:
    if game.teams:
        _, left, right, _, _ = game.teams[0]
        return left if side == "l" else right
    return "base_left" if side == "l" else "base_right"


def build_placements(
    name: str, description: str, game: GameLog, players: list[dict], starts: list[tuple[int, int]], extra: dict
) -> Placements:
    """``starts``: (trial number, start cycle) pairs whose shows hold the placements."""
    rows = [game.index(cycle) for _, cycle in starts]
    tracks = [game.players[p["name"]] for p in players]
    meta = {"kind": "placements", "name": name, "description": description, "players": players}
    meta.update(extra)
    return Placements(
        meta=meta,
        trial=np.array([trial for trial, _ in starts], dtype=np.int64),
        start=np.array([cycle for _, cycle in starts], dtype=np.int64),
        ball=game.ball[rows, :2].copy(),
        players=np.stack([t.position[rows] for t in tracks], axis=1),
        body=np.stack([t.body[rows] for t in tracks], axis=1),
    )
