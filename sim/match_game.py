"""A full match played by two teams, each player deciding from its own view.

``sim.match.Match`` is the engine and the referees; ``MatchGame`` adds what the players know
(``sim.perception.Perception``: the view cone, noise and memory HFO's seats have, the left team as
its "offense" and the right as its "defense", each in its own team's frame) and asks each team
for its players' commands once a cycle. A team is any object with ``reset(side, players, seed)``
and ``act(views) -> commands`` (``Team``); ``views`` has one ``PlayerView`` per player of the team,
built from that player's own beliefs only, and a command is a ``sim.actions.Action`` (the server's
meaning, directions relative to the body) or a ``Move`` (rcssserver's ``move``, before a kick-off
and after a goal). Everything a view holds is in the team's frame: its own goal at ``x = -52.5``,
whichever side it plays on (rcssserver turns the right team's sensations round the same way).

``play_match(left, right, rules=..., seed=...)`` plays one match to its end and returns a
``MatchRecord`` (the score, the referee's calls, cycles and wall time).
"""

from __future__ import annotations

import math
import time as clock
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
from numba import njit

from sim.actions import NOOP, sanitize
from sim.match import LEFT, MODE_NAMES, TAKER, Call, Match, MatchRules, PlayMode
from sim.params import ServerParams
from sim.perception import Perception

#: how many cycles old a belief may be and still be given to the player (librcsc's validity window
#: for the ball is 10; players are forgotten after ``memory_cycles``)
BALL_VALID = 10


#: the default kick-off places, team frame (own goal at x = -52.5), row k for team index k: a 4-4-2
#: with the kick-off taker (row 9) next to the ball; the side not kicking off has x at most -10 m.
#: (``teachers.teams``' formation teams and ``sim.soccer_v0``'s kick-off placement use them.)
KICK_OFF = np.array(
    [
        (-50.0, 0.0),
        (-35.0, -18.0),
        (-38.0, -6.0),
        (-38.0, 6.0),
        (-35.0, 18.0),
        (-18.0, -20.0),
        (-20.0, -6.0),
        (-20.0, 6.0),
        (-18.0, 20.0),
        (-0.4, 0.0),
        (-1.0, 10.0),
    ]
)


class Move(NamedTuple):
    """rcssserver's ``move`` command: put the player at ``(x, y)`` of its team's frame."""

    x: float
    y: float


@dataclass
class PlayerView:
    """What one player knows this cycle, in its team's frame (own goal at x = -52.5)."""

    index: int  #: the player's index in its team (0: the goalie when the team has one)
    goalie: bool
    side: int  #: LEFT (1) or RIGHT (-1), for the record; nothing else here depends on it
    mode: PlayMode  #: the play mode as the referee announced it
    ours: bool | None  #: whose set play it is: True ours, False theirs, None neither (play on, drop ball)
    time: int
    score: tuple[int, int]  #: (ours, theirs)
    position: np.ndarray  #: where it believes it is
    velocity: np.ndarray  #: its own velocity as it senses it
    body: float  #: the direction it believes it faces (degrees)
    stamina: float
    ball: np.ndarray | None  #: where it believes the ball is (None: not seen within ``BALL_VALID`` cycles)
    ball_velocity: np.ndarray | None
    ball_age: int  #: cycles since it saw the ball
    kickable: bool  #: the ball within its kickable area, as it believes
    teammates: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  #: believed positions (m, 2)
    teammate_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  #: their team indices
    opponents: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    opponent_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    holding: bool = False  #: it is the goalie holding the ball after a catch
    kicks_off: bool = False  #: its team takes the next (or the current) kick-off


class Team(Protocol):
    name: str

    def reset(self, side: int, players: int, seed: int) -> None: ...

    def act(self, views: list[PlayerView]) -> list: ...


@dataclass
class MatchRecord:
    left: str
    right: str
    score: tuple[int, int]
    calls: list[Call]
    cycles: int  #: server cycles played (the clock's and the stopped ones)
    seconds: float
    seed: int
    invalid: tuple[int, int] = (0, 0)  #: commands each team sent that had to be changed or dropped

    @property
    def cycles_per_second(self) -> float:
        return self.cycles / max(self.seconds, 1e-9)

    def summary(self) -> dict:
        return {
            "left": self.left,
            "right": self.right,
            "score": list(self.score),
            "cycles": self.cycles,
            "seconds": round(self.seconds, 3),
            "cycles_per_s": round(self.cycles_per_second, 1),
            "calls": {name: sum(1 for c in self.calls if c.mode.log_name == name) for name in _CALLED},
            "invalid": list(self.invalid),
        }


_CALLED = [name for name in MODE_NAMES if name and not name.startswith(("penalty", "foul_push", "foul_multiple"))]


class MatchGame:
    """A ``Match`` with every player's perception, stepped with commands from two teams' views."""

    def __init__(
        self,
        left: int = 11,
        right: int = 11,
        rules: MatchRules | None = None,
        params: ServerParams | None = None,
        *,
        seed: int = 0,
        deterministic: bool = False,
        fullstate: bool = False,
    ):
        self.params = params or ServerParams()
        self.match = Match(left, right, rules, self.params, seed=seed, deterministic=deterministic)
        self.counts = (left, right)
        self.perception = Perception(self.params, left, right, fullstate=fullstate)
        self.perception.reset(seed)
        self.perception.update(self.match.world)
        self.invalid = [0, 0]
        self.last_invalid: list[str | None] = [None] * (left + right)
        reach = self.params.player_size + self.params.ball_size + self.params.kickable_margin
        self._reach2 = reach * reach
        self._goalies = self.match.goalie_flags.tolist()

    def team_seats(self, side: int) -> range:
        left, right = self.counts
        return range(left) if side == LEFT else range(left, left + right)

    def views(self, side: int) -> list[PlayerView]:
        """Every player of ``side``'s view, from its own beliefs only."""
        match, perception = self.match, self.perception
        left = side == LEFT
        first, last = (0, self.counts[0]) if left else (self.counts[0], self.counts[0] + self.counts[1])
        sign = 1.0 if left else -1.0
        mode = match.mode
        taker = TAKER.get(mode)
        ours = None if taker is None else taker == side
        kicks_off = match.kick_off_side == side  # before a kick-off and after a goal: the next kick-off's
        score = (match.score[0], match.score[1]) if left else (match.score[1], match.score[0])
        if perception.fullstate:  # no self-estimate is kept: the player knows itself exactly
            world = match.world
            own = world.position[first + 1 : last + 1] * sign
            own_velocity = world.velocity[first + 1 : last + 1] * sign
            body = world.body_angle[first:last]
        else:
            estimates = perception.estimate[first:last]
            own, own_velocity, body = estimates[:, 0:2] * sign, estimates[:, 2:4] * sign, estimates[:, 4]
        bodies = ((body + (0.0 if left else 180.0) + 180.0) % 360.0 - 180.0).tolist()
        balls, ball_velocities, ages, mate_places, mate_ids, mate_ends, rival_places, rival_ids, rival_ends = (
            _team_beliefs(
                perception.memory_position,
                perception.memory_velocity,
                perception.memory_age,
                perception.identified,
                first,
                last,
                self.counts[0],
                sign,
                self.params.memory_cycles,
            )
        )
        count = last - first
        ball_ages, mate_ends, rival_ends = ages.tolist(), mate_ends.tolist(), rival_ends.tolist()
        own_xy, ball_xy = own.tolist(), balls.tolist()
        own_rows, own_velocity_rows = list(own), list(own_velocity)  # each row a view, as own[k] is
        ball_rows, ball_velocity_rows = list(balls), list(ball_velocities)
        stamina = match.world.stamina[first:last].tolist()
        goalies, catcher, now, reach2 = self._goalies, match.ball_catcher, match.time, self._reach2
        out = []
        mate_start = rival_start = 0
        for k in range(count):
            seat = first + k
            age = ball_ages[k]
            ball = ball_velocity = None
            kickable = False
            if age < BALL_VALID:
                ball = ball_rows[k]
                ball_velocity = ball_velocity_rows[k]
                (bx, by), (px, py) = ball_xy[k], own_xy[k]
                dx, dy = bx - px, by - py
                kickable = dx * dx + dy * dy <= reach2
            mate_end, rival_end = mate_ends[k], rival_ends[k]
            out.append(
                PlayerView(
                    index=k,
                    goalie=goalies[seat],
                    side=side,
                    mode=mode,
                    ours=ours,
                    time=now,
                    score=score,
                    position=own_rows[k],
                    velocity=own_velocity_rows[k],
                    body=bodies[k],
                    stamina=stamina[k],
                    ball=ball,
                    ball_velocity=ball_velocity,
                    ball_age=age,
                    kickable=kickable,
                    teammates=mate_places[mate_start:mate_end],
                    teammate_ids=mate_ids[mate_start:mate_end],
                    opponents=rival_places[rival_start:rival_end],
                    opponent_ids=rival_ids[rival_start:rival_end],
                    holding=catcher == seat,
                    kicks_off=kicks_off,
                )
            )
            mate_start, rival_start = mate_end, rival_end
        return out

    def step(self, left_commands, right_commands) -> None:
        """One cycle: each team's commands (one per player: an ``Action``, a ``Move`` or anything a
        team returned, which is sanitized; a broken one plays NOOP and is counted)."""
        match, last_invalid = self.match, self.last_invalid
        commands = []
        for team, (side, given) in enumerate(((LEFT, left_commands), (-LEFT, right_commands))):
            seats = self.team_seats(side)
            given = list(given) if given is not None else []
            for k, seat in enumerate(seats):
                command = given[k] if k < len(given) else NOOP
                if isinstance(command, Move):
                    x, y = float(command.x), float(command.y)
                    if not match.move(seat, x, y) and not (math.isfinite(x) and math.isfinite(y)):
                        self.invalid[team] += 1
                    command = NOOP
                clean, reason = sanitize(command)
                last_invalid[seat] = reason
                if reason is not None:
                    self.invalid[team] += 1
                kind, power, direction = clean
                commands += (int(kind), power, direction)  # a flat list of plain numbers converts fastest
        match.step(np.array(commands, dtype=np.float64).reshape(match.num_players, 3))
        self.perception.update(match.world)


@njit(cache=True)
def _team_beliefs(
    memory_position, memory_velocity, memory_age, identified, first, last, left_count, sign, memory_cycles
):
    """What the players ``first..last-1`` (one team) believe, in their team's frame (``sign``): the
    ball's place and velocity and its age, and the other players each one knows (seen within
    ``memory_cycles`` and identified), its teammates' places and team indices one player after the
    other, each player's run ending at ``*_ends[k]``, and the same for its opponents."""
    count, n = last - first, memory_position.shape[1] - 1
    balls = np.empty((count, 2))
    ball_velocities = np.empty((count, 2))
    ages = np.empty(count, dtype=np.int64)
    mate_places = np.empty((count * n, 2))
    rival_places = np.empty((count * n, 2))
    mate_ids = np.empty(count * n, dtype=np.int64)
    rival_ids = np.empty(count * n, dtype=np.int64)
    mate_ends = np.empty(count, dtype=np.int64)
    rival_ends = np.empty(count, dtype=np.int64)
    mates = rivals = 0
    for k in range(count):
        i = first + k
        for c in range(2):
            balls[k, c] = memory_position[i, 0, c] * sign
            ball_velocities[k, c] = memory_velocity[i, 0, c] * sign
        ages[k] = memory_age[i, 0]
        for j in range(n):
            if j == i or not (memory_age[i, j + 1] < memory_cycles and identified[i, j + 1]):
                continue
            index = j if j < left_count else j - left_count
            if (j < left_count) == (i < left_count):
                mate_places[mates, 0] = memory_position[i, j + 1, 0] * sign
                mate_places[mates, 1] = memory_position[i, j + 1, 1] * sign
                mate_ids[mates] = index
                mates += 1
            else:
                rival_places[rivals, 0] = memory_position[i, j + 1, 0] * sign
                rival_places[rivals, 1] = memory_position[i, j + 1, 1] * sign
                rival_ids[rivals] = index
                rivals += 1
        mate_ends[k], rival_ends[k] = mates, rivals
    return (
        balls,
        ball_velocities,
        ages,
        mate_places[:mates],
        mate_ids[:mates],
        mate_ends,
        rival_places[:rivals],
        rival_ids[:rivals],
        rival_ends,
    )


def _safe(team: Team, views: list[PlayerView]) -> list:
    try:
        return team.act(views)
    except Exception as error:  # a broken team plays NOOP for the cycle, counted as invalid
        return [error] * len(views)


def play_match(
    left: Team,
    right: Team,
    *,
    rules: MatchRules | None = None,
    seed: int = 0,
    players: tuple[int, int] = (11, 11),
    deterministic: bool = False,
    fullstate: bool = False,
    max_cycles: int | None = None,
    on_start: Callable[[MatchGame], None] | None = None,
) -> MatchRecord:
    """Play a match to its end (time over) and return its record. ``on_start`` is handed the game
    before the first cycle (``sim.match_log`` attaches its recorder so)."""
    game = MatchGame(*players, rules, seed=seed, deterministic=deterministic, fullstate=fullstate)
    if on_start is not None:
        on_start(game)
    left.reset(LEFT, players[0], seed)
    right.reset(-LEFT, players[1], seed + 1)
    rules = game.match.rules
    limit = max_cycles if max_cycles is not None else 4 * (rules.maximum_time + 500)
    start = clock.perf_counter()
    cycles = 0
    while not game.match.over and cycles < limit:
        game.step(_safe(left, game.views(LEFT)), _safe(right, game.views(-LEFT)))
        cycles += 1
    seconds = clock.perf_counter() - start
    match = game.match
    return MatchRecord(
        left=getattr(left, "name", type(left).__name__),
        right=getattr(right, "name", type(right).__name__),
        score=(match.score[0], match.score[1]),
        calls=list(match.calls),
        cycles=cycles,
        seconds=seconds,
        seed=seed,
        invalid=(game.invalid[0], game.invalid[1]),
    )


__all__ = ["BALL_VALID", "KICK_OFF", "MatchGame", "MatchRecord", "Move", "PlayerView", "Team", "play_match"]
