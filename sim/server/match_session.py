"""Full matches behind the match server: ``MatchSession`` plays 11 v 11 (or m v n) matches of a
``sim.match_game.MatchGame`` whose seats are network agents (a team client serving all of its
team's seats, docs/PROTOCOL.md "Full matches") or teams played in-process.

A served match is the in-process one: match ``k`` is a ``MatchGame(rules=..., seed=s)`` with
``s = trial_seed(config.seed, k)``, the left team reset with ``(LEFT, left_players, s)`` and the
right one with ``(RIGHT, right_players, s + 1)``, exactly as ``sim.match_game.play_match`` does;
each cycle every seat gets its own ``PlayerView`` (every field: as JSON, or with
``observation_encoding = "f64"`` as one block of float64 values, ``view_f64``) and answers with one
command, so two team clients that run ``teachers.teams`` teams on the views they receive play
``play_match``'s match, cycle for cycle (tests/test_server_full_match.py).

Seats: the left team's (index 0..L-1, team ``"left"``, unum 1..L, the first the goalie) then the
right team's (team ``"right"``). A join names its side as its ``team``; the join reply names the
teams that play (``match.names``). A seat without an action plays NOOP (a late one gets ``late``).
Local and fallback seats are played by a team object (``reset(side, players, seed)``,
``act(views)``): ``team_policies(side, team)`` gives the per-seat stand-ins the server takes as
seat policies (the team decides once a cycle for all of its views; sim/ never imports a team:
the league layer resolves names, ``league.commands.serve_match``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.actions import NOOP, Action
from sim.config import ConfigError, check_ranges, from_mapping, ranged
from sim.match import LEFT, RIGHT, MatchRules, PlayMode
from sim.match_game import MatchGame, Move, PlayerView, _safe
from sim.policy import Policy
from sim.server.action_sets import LOW_LEVEL_NAMES, parse_low_level
from sim.server.protocol import PLAYING, BadMessage
from sim.server.session import SeatInfo, Session
from sim.trial import trial_seed

MOVE = len(LOW_LEVEL_NAMES)  #: the move command's type number (6), after the low-level set's 0..5
ACTION_NAMES = {**LOW_LEVEL_NAMES, "MOVE": MOVE}
ENCODING = "json"  #: a full-match seat's observations by default: the view as a JSON object
F64 = "f64"  #: the view as one block of little-endian float64 values (``view_f64``), the JSON head beside it
ENCODINGS = (ENCODING, F64)  #: the encodings a full-match seat may ask for (both may join a bundle)
#: where a move may put a player: the pitch and 5 m round it (rcssserver's pitch margin), team frame
MOVE_BOUNDS = (57.5, 39.0)
#: the play modes in which every player may move (the goalie holding the ball may in its free kick too)
MOVE_MODES = frozenset((PlayMode.BEFORE_KICK_OFF, PlayMode.AFTER_GOAL_L, PlayMode.AFTER_GOAL_R))
#: the status of a match's last message (every other message's is ``IN_GAME``)
OVER = "TIME_OVER"
VIEW_FIELDS = (
    "index",
    "goalie",
    "side",
    "mode",
    "ours",
    "time",
    "score",
    "position",
    "velocity",
    "body",
    "stamina",
    "ball",
    "ball_velocity",
    "ball_age",
    "kickable",
    "teammates",
    "teammate_ids",
    "opponents",
    "opponent_ids",
    "holding",
    "kicks_off",
)
#: the fixed head of a view's "f64" block, one float64 each (flags 1.0 or 0.0; ``ours`` 1 ours, 0
#: theirs, -1 neither; ``ball`` and ``ball_velocity`` zeros unless ``ball_seen``); after it come
#: ``teammates`` (2m values: x, y per player), ``teammate_ids`` (m), ``opponents`` (2n), ``opponent_ids`` (n)
F64_HEAD = (
    "index",
    "goalie",
    "side",
    "mode",
    "ours",
    "time",
    "score_ours",
    "score_theirs",
    "x",
    "y",
    "vx",
    "vy",
    "body",
    "stamina",
    "ball_seen",
    "ball_x",
    "ball_y",
    "ball_vx",
    "ball_vy",
    "ball_age",
    "kickable",
    "holding",
    "kicks_off",
    "teammates_count",
    "opponents_count",
)
F64_FIELDS = (*F64_HEAD, "teammates", "teammate_ids", "opponents", "opponent_ids")
HEAD = len(F64_HEAD)


@dataclass(frozen=True)
class MatchConfig:
    """The ``[match]`` table of a server config: the matches served, their rules and who plays."""

    half_time: int = ranged(3000, ">= 1")  #: cycles per half (``MatchRules.half_time``)
    extra_half_time: int = ranged(1000, ">= 0")  #: cycles per extra half
    nr_extra_halfs: int = ranged(0, ">= 0")  #: extra halves played after a draw (0: a match ends at full time)
    kick_off_wait: int = ranged(100, ">= 0")  #: cycles before each kick-off (rcssserver's auto mode)
    left_players: int = ranged(11, "[1, 11]")
    right_players: int = ranged(11, "[1, 11]")
    matches: int = ranged(1, ">= 0")  #: matches to play; match k is seeded trial_seed(seed, k)
    seed: int = 0
    #: who plays each team: "remote" (a team client joins its seats) or a team the server plays
    #: in-process (a ``teachers.teams`` name, resolved by the league layer)
    left: str = "remote"
    right: str = "remote"
    #: the team names in the records (empty: the team played, or "left"/"right" for a remote team)
    left_name: str = ""
    right_name: str = ""
    #: who plays a remote seat whose client has gone (or never came, after ``wait_s``): a team
    #: (``teachers.teams``) or "none" (the seat plays NOOP)
    fallback: str = "formation"
    #: seconds the first match waits for its remote seats before starting without the missing ones
    #: (their fallback plays them); 0: it waits until every remote seat is taken
    wait_s: float = ranged(0.0, ">= 0")

    def __post_init__(self):
        problems = check_ranges(self)
        for name in ("left", "right", "fallback"):
            if not getattr(self, name):
                problems.append(f"{name} must name a team (or 'remote'{', none' if name == 'fallback' else ''})")
        if self.fallback == "remote":
            problems.append("fallback must be a team or 'none', not 'remote'")
        if problems:
            raise ConfigError("[match] " + "; ".join(problems))

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[match]") -> MatchConfig:
        return from_mapping(cls, values, where)

    @property
    def rules(self) -> MatchRules:
        return MatchRules(
            half_time=self.half_time,
            extra_half_time=self.extra_half_time,
            nr_extra_halfs=self.nr_extra_halfs,
            kick_off_wait=self.kick_off_wait,
        )

    @property
    def players(self) -> tuple[int, int]:
        return self.left_players, self.right_players

    @property
    def names(self) -> tuple[str, str]:
        """The team names in the records and the join reply."""
        return (
            self.left_name or (self.left if self.left != "remote" else "left"),
            self.right_name or (self.right if self.right != "remote" else "right"),
        )


@dataclass
class MatchSessionRecord:
    """One served match: its ``MatchRecord``-like result and, when logs are kept, its full-match log."""

    trial: int
    seed: int
    teams: tuple[str, str]
    score: tuple[int, int]
    cycles: int
    invalid: tuple[int, int]
    calls: dict
    log: object = None  #: a ``sim.match_log.FullMatchLog`` (``MatchSession(logs=True)``)

    def summary(self) -> dict:
        return {
            "trial": self.trial,
            "seed": self.seed,
            "left": self.teams[0],
            "right": self.teams[1],
            "score": list(self.score),
            "cycles": self.cycles,
            "invalid": list(self.invalid),
            "calls": self.calls,
        }


class TeamSeat:
    """A seat played by an in-process team (a local or fallback seat): the server's per-seat policy
    for seat ``k`` of ``side``. The team decides once a cycle for all of its side's views."""

    def __init__(self, player: _TeamPlayer, k: int):
        self.player, self.k = player, k

    def reset(self, spec, seed: int) -> None:  # the session resets the team itself
        return None

    def act(self, observation):
        return self.player.command(self.k)


class _TeamPlayer:
    """One in-process team of a session: reset once a match, asked once a cycle."""

    def __init__(self, session: MatchSession, side: int, team):
        self.session, self.side, self.team = session, side, team
        self.reset_for: int | None = None
        self.cycle: tuple[int, int] | None = None
        self.commands: list = []

    def reset(self, trial: int, seed: int) -> None:
        if self.reset_for != trial:
            self.reset_for = trial
            players = self.session.config.players[0 if self.side == LEFT else 1]
            self.team.reset(self.side, players, seed if self.side == LEFT else seed + 1)

    def command(self, k: int):
        session = self.session
        now = (session.trial, session.cycle)
        if self.cycle != now:
            self.cycle = now
            views = session.views[0 if self.side == LEFT else 1]
            self.commands = list(_safe(self.team, views) or [])
        return self.commands[k] if k < len(self.commands) else NOOP


class MatchSession(Session):
    """Full matches on one field: seats are the left team's players, then the right team's."""

    kind = "match"
    teams = ("left", "right")
    action_sets = ()
    idle_action = NOOP
    idle_name = "NOOP"
    bundle_encodings = ENCODINGS

    def __init__(self, config: MatchConfig, *, logs: bool = False, on_cycle: Callable | None = None):
        """``logs``: every match is recorded (``sim.match_log.MatchRecorder``) and its record holds
        the log, the one ``play_logged_match`` gives for the same teams and seed."""
        self.config, self.logs = config, logs
        self.rules = config.rules
        left, right = config.players
        self.counts = (left, right)
        self.trials = config.matches
        self.join_wait_s = config.wait_s or None
        self.seats = [SeatInfo("left", k + 1, k == 0) for k in range(left)] + [
            SeatInfo("right", k + 1, k == 0) for k in range(right)
        ]
        self.names = config.names
        self.trial, self.cycle, self.seed = -1, 0, 0
        self.game: MatchGame | None = None
        self.views: tuple[list, list] = ([], [])
        self._mode = PlayMode.BEFORE_KICK_OFF
        self._catcher: int | None = None
        self._recorder = None
        self._players: list[_TeamPlayer] = []

    # -- in-process teams --------------------------------------------------------------------------
    def team_policies(self, side: int, team) -> list[TeamSeat]:
        """The seat policies (local seats, or fallbacks) of ``side``'s seats played by ``team``,
        one per seat of that side, in seat order: ``MatchServer(session, seats, fallback=...)``."""
        player = _TeamPlayer(self, side, team)
        self._players.append(player)
        count = self.counts[0 if side == LEFT else 1]
        return [TeamSeat(player, k) for k in range(count)]

    def warm_up(self) -> None:
        # the engine's and perception's compiled kernels load while the agents join
        game = MatchGame(*self.counts, MatchRules(half_time=5, nr_extra_halfs=0), seed=0)
        for _ in range(3):
            game.views(LEFT), game.views(RIGHT)
            game.step([], [])

    # -- the wire ----------------------------------------------------------------------------------
    def encoding(self, requested) -> str:
        if requested is None:
            return ENCODING
        if requested not in ENCODINGS:
            raise BadMessage(
                "wrong_schema",
                f"observation_encoding must be one of {', '.join(map(repr, ENCODINGS))} (or left out: "
                f"{ENCODING!r}) in a full match, got {requested!r:.40}",
            )
        return requested

    def join_fields(self, index: int, action_set: str, encoding: str = "") -> dict:
        left = index < self.counts[0]
        config = self.config
        encoding = encoding or ENCODING
        fields = F64_FIELDS if encoding == F64 else VIEW_FIELDS
        return {
            "side": "left" if left else "right",
            "observation": {"kind": "player_view", "encoding": encoding, "fields": list(fields)},
            "actions": ACTION_NAMES,
            "match": {
                "names": list(self.names),
                "players": list(self.counts),
                "half_time": config.half_time,
                "extra_half_time": config.extra_half_time,
                "nr_extra_halfs": config.nr_extra_halfs,
                "kick_off_wait": config.kick_off_wait,
                "matches": config.matches,
                "seed": config.seed,
            },
        }

    def parse_action(self, value, seat) -> object:
        kind = value[0] if isinstance(value, list) and value else value
        if (isinstance(kind, str) and kind.upper() == "MOVE") or (type(kind) is int and kind == MOVE):
            return self._parse_move(value, seat.index)
        try:
            return Action(*parse_low_level(value))
        except BadMessage as error:
            if error.code == "unknown_action":  # name the move command among the types
                raise BadMessage("unknown_action", f'{error.detail}; or MOVE {MOVE} ["MOVE", x, y]') from None
            raise

    def _parse_move(self, value, index: int) -> Move:
        if not isinstance(value, list) or len(value) != 3:
            raise BadMessage("wrong_schema", f'a move is ["MOVE", x, y], got {value!r:.60}')
        numbers = []
        for number, name, bound in zip(value[1:], ("x", "y"), MOVE_BOUNDS, strict=True):
            if isinstance(number, bool) or not isinstance(number, (int, float)):
                raise BadMessage("wrong_type", f"move's {name} must be a number, got {number!r:.40}")
            if not math.isfinite(number):
                raise BadMessage("not_finite", f"move's {name} must be finite, got {number}")
            if not -bound <= number <= bound:
                raise BadMessage(
                    "out_of_range",
                    f"move's {name} = {number:g} is off the pitch and its margin (|{name}| <= {bound:g})",
                )
            numbers.append(float(number))
        mode, catcher = self._mode, self._catcher
        if mode not in MOVE_MODES and not (mode in (PlayMode.FREE_KICK_L, PlayMode.FREE_KICK_R) and catcher == index):
            raise BadMessage(
                "illegal_move",
                f"move is allowed before a kick-off and after a goal (and for the goalie holding the ball in "
                f"its free kick); the play mode is {mode.log_name}",
            )
        return Move(*numbers)

    def encode(self, seat, head: str, seed: int, observation: PlayerView) -> tuple[bytes, bytes]:
        seed = seed if seat.index < self.counts[0] else seed + 1
        if seat.encoding == F64:  # the block's bytes are the payload, the JSON head rides in the attachment
            block = view_f64(observation)
            return block.tobytes(), f'{head}{seed},{self._state},"size":{len(block)}}}'.encode()
        return f'{head}{seed},{self._state},"view":{view_json(observation)}}}'.encode(), b""

    def encode_bundle(self, seats, head: str, seed: int, observations) -> tuple[list, bytes]:
        # every seat's view in its seat's encoding (the JSON object, or the "f64" block's bytes);
        # the header lists the seats and the parts' lengths in bytes
        parts = [
            view_f64(observations[seat.index]).tobytes()
            if seat.encoding == F64
            else view_json(observations[seat.index]).encode()
            for seat in seats
        ]
        left = seats[0].index < self.counts[0]  # a bundle is one team's
        indices = ",".join(str(seat.index) for seat in seats)
        sizes = ",".join(str(len(part)) for part in parts)
        header = f'{head}{seed if left else seed + 1},{self._state},"seats":[{indices}],"sizes":[{sizes}]}}'
        return parts, header.encode()

    @property
    def _state(self) -> str:
        match = self.game.match
        return (
            f'"mode":"{match.mode.log_name}","score":[{int(match.score[0])},{int(match.score[1])}],"time":{match.time}'
        )

    # -- the game ----------------------------------------------------------------------------------
    def begin(self, trial: int) -> tuple[int, list]:
        seed = trial_seed(self.config.seed, trial)
        self.trial, self.cycle, self.seed = trial, 0, seed
        self.game = MatchGame(*self.counts, self.rules, seed=seed)
        if self.logs:
            from sim.match_log import MatchRecorder  # only with logs: sim.match_log loads the log machinery

            self._recorder = MatchRecorder(self.game.match, teams=self.names, seed=seed)
        return seed, self._observe()

    def _observe(self) -> list:
        game = self.game
        self.views = (game.views(LEFT), game.views(RIGHT))
        self._mode, self._catcher = game.match.mode, game.match.ball_catcher
        return [*self.views[0], *self.views[1]]

    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        if seed != self.seed:
            raise ValueError(f"seed {seed} is not the seed of the match begun ({self.seed})")
        if isinstance(policy, TeamSeat):
            policy.player.reset(self.trial, seed)
        else:
            raise TypeError(
                f"a full match's seats are played by teams (MatchSession.team_policies), got {policy!r:.60}"
            )

    def act(self, policy: Policy, observation) -> object:
        return policy.act(observation)

    def step(self, actions: list) -> tuple[list, str, object]:
        game = self.game
        left = self.counts[0]
        calls = len(game.match.calls)
        game.step(actions[:left], actions[left:])
        self.cycle += 1
        observations = self._observe()
        events = [call.mode.log_name for call in game.match.calls[calls:]]
        return observations, OVER if game.match.over else PLAYING, events

    def record(self, trial: int, seed: int) -> MatchSessionRecord:
        if (trial, seed) != (self.trial, self.seed):
            raise ValueError(f"match {trial} (seed {seed}) is not the match begun ({self.trial})")
        game = self.game
        match = game.match
        invalid = (game.invalid[0], game.invalid[1])
        calls: dict = {}
        for call in match.calls:
            calls[call.mode.log_name] = calls.get(call.mode.log_name, 0) + 1
        log = self._recorder.finish(invalid=invalid) if self._recorder is not None else None
        return MatchSessionRecord(
            trial, seed, self.names, (int(match.score[0]), int(match.score[1])), self.cycle, invalid, calls, log
        )

    def cycle_record(self, trial, cycle, status, events, actions, late) -> dict:
        match = self.game.match
        world = match.world
        commands = np.array([_command_row(action) for action in actions], dtype=np.float64).reshape(-1, 3)
        return {
            "trial": trial,
            "cycle": cycle,
            "status": status,
            "events": list(events),
            "late": list(late),
            "actions": commands,
            "mode": match.mode.log_name,
            "time": int(match.time),
            "score": [int(match.score[0]), int(match.score[1])],
            "ball": world.position[0].copy(),
            "ball_velocity": world.velocity[0].copy(),
            "players": world.position[1:].copy(),
            "player_velocities": world.velocity[1:].copy(),
            "body_angles": world.body_angle.copy(),
            "stamina": world.stamina.copy(),
        }


def _command_row(action) -> tuple[float, float, float]:
    """A seat's command of the cycle as the monitor's row: ``[type, power, direction]``, a move as
    ``[6, x, y]``, anything else a team returned as NOOP."""
    if isinstance(action, Move):
        return float(MOVE), float(action.x), float(action.y)
    if isinstance(action, Action):
        return float(action.type), float(action.power), float(action.direction)
    return float(NOOP.type), 0.0, 0.0


def _pairs(array) -> list:
    return array.tolist() if isinstance(array, np.ndarray) else [list(map(float, row)) for row in array]


def view_json(view: PlayerView) -> str:
    """A ``PlayerView`` as the JSON object a full-match observation carries (``view_from_json`` reads
    it back): every field, arrays as lists, floats exact (Python's shortest repr of a float64)."""
    ball, ball_velocity = view.ball, view.ball_velocity
    return json.dumps(
        {
            "index": int(view.index),
            "goalie": bool(view.goalie),
            "side": int(view.side),
            "mode": int(view.mode),
            "ours": None if view.ours is None else bool(view.ours),
            "time": int(view.time),
            "score": [int(view.score[0]), int(view.score[1])],
            "position": _pairs(view.position),
            "velocity": _pairs(view.velocity),
            "body": float(view.body),
            "stamina": float(view.stamina),
            "ball": None if ball is None else _pairs(ball),
            "ball_velocity": None if ball_velocity is None else _pairs(ball_velocity),
            "ball_age": int(view.ball_age),
            "kickable": bool(view.kickable),
            "teammates": _pairs(view.teammates),
            "teammate_ids": [int(i) for i in view.teammate_ids],
            "opponents": _pairs(view.opponents),
            "opponent_ids": [int(i) for i in view.opponent_ids],
            "holding": bool(view.holding),
            "kicks_off": bool(view.kicks_off),
        },
        separators=(",", ":"),
    )


def view_from_json(data: dict) -> PlayerView:
    """The ``PlayerView`` a full-match observation's view object describes (``view_json``'s inverse)."""
    ball, ball_velocity = data["ball"], data["ball_velocity"]
    return PlayerView(
        index=int(data["index"]),
        goalie=bool(data["goalie"]),
        side=int(data["side"]),
        mode=PlayMode(data["mode"]),
        ours=data["ours"],
        time=int(data["time"]),
        score=(int(data["score"][0]), int(data["score"][1])),
        position=np.array(data["position"], dtype=np.float64),
        velocity=np.array(data["velocity"], dtype=np.float64),
        body=float(data["body"]),
        stamina=float(data["stamina"]),
        ball=None if ball is None else np.array(ball, dtype=np.float64),
        ball_velocity=None if ball_velocity is None else np.array(ball_velocity, dtype=np.float64),
        ball_age=int(data["ball_age"]),
        kickable=bool(data["kickable"]),
        teammates=np.array(data["teammates"], dtype=np.float64).reshape(-1, 2),
        teammate_ids=np.array(data["teammate_ids"], dtype=np.int64),
        opponents=np.array(data["opponents"], dtype=np.float64).reshape(-1, 2),
        opponent_ids=np.array(data["opponent_ids"], dtype=np.int64),
        holding=bool(data["holding"]),
        kicks_off=bool(data["kicks_off"]),
    )


def _xy(value) -> list:
    return value.tolist() if isinstance(value, np.ndarray) else [float(value[0]), float(value[1])]


def view_f64(view: PlayerView) -> np.ndarray:
    """A ``PlayerView`` as a full-match observation's "f64" block (``view_from_f64`` reads it back):
    the ``F64_HEAD`` values, then the teammates' places and indices and the opponents'; every
    number exact (the floats are the view's float64 values, the integers small enough for a float64)."""
    ball, ball_velocity, ours = view.ball, view.ball_velocity, view.ours
    seen = ball is not None
    bx, by = _xy(ball) if seen else (0.0, 0.0)
    bvx, bvy = _xy(ball_velocity) if seen and ball_velocity is not None else (0.0, 0.0)
    mates = np.asarray(view.teammates, dtype=np.float64).reshape(-1)
    rivals = np.asarray(view.opponents, dtype=np.float64).reshape(-1)
    head = np.array(
        [
            view.index,
            view.goalie,
            view.side,
            int(view.mode),
            -1.0 if ours is None else float(ours),
            view.time,
            view.score[0],
            view.score[1],
            *_xy(view.position),
            *_xy(view.velocity),
            view.body,
            view.stamina,
            seen,
            bx,
            by,
            bvx,
            bvy,
            view.ball_age,
            view.kickable,
            view.holding,
            view.kicks_off,
            len(mates) // 2,
            len(rivals) // 2,
        ],
        dtype=np.float64,
    )
    return np.concatenate((head, mates, view.teammate_ids, rivals, view.opponent_ids)).astype("<f8", copy=False)


def view_from_f64(block: np.ndarray) -> PlayerView:
    """The ``PlayerView`` an "f64" block describes (``view_f64``'s inverse; a float64 array, e.g.
    ``numpy.frombuffer(part, "<f8")``). Its arrays are views of ``block``. ``ValueError`` for a
    block whose length does not fit its counts."""
    if len(block) < HEAD:
        raise ValueError(f"an f64 view has at least {HEAD} values, got {len(block)}")
    h = block[:HEAD].tolist()
    m, n = int(h[23]), int(h[24])
    if m < 0 or n < 0 or len(block) != HEAD + 3 * (m + n):
        raise ValueError(
            f"an f64 view of {m} teammates and {n} opponents has {HEAD + 3 * (m + n)} values, got {len(block)}"
        )
    a = HEAD + 2 * m
    b = a + m
    c = b + 2 * n
    seen = h[14] != 0.0
    ours = h[4]
    return PlayerView(
        index=int(h[0]),
        goalie=h[1] != 0.0,
        side=int(h[2]),
        mode=PlayMode(int(h[3])),
        ours=None if ours < 0 else ours > 0,
        time=int(h[5]),
        score=(int(h[6]), int(h[7])),
        position=block[8:10],
        velocity=block[10:12],
        body=h[12],
        stamina=h[13],
        ball=block[15:17] if seen else None,
        ball_velocity=block[17:19] if seen else None,
        ball_age=int(h[19]),
        kickable=h[20] != 0.0,
        teammates=block[HEAD:a].reshape(m, 2),
        teammate_ids=block[a:b].astype(np.int64),
        opponents=block[b:c].reshape(n, 2),
        opponent_ids=block[c:].astype(np.int64),
        holding=h[21] != 0.0,
        kicks_off=h[22] != 0.0,
    )


def command_value(command, view: PlayerView) -> list:
    """A team's command for ``view``'s player as an action message's ``action``: ``[type, power,
    direction]``, ``["MOVE", x, y]``; a move the play mode does not allow, or anything that is no
    command (None, an exception, NaN), goes as NOOP, which is what the game would make of it."""
    if isinstance(command, Move):
        x, y = float(command.x), float(command.y)
        allowed = view.mode in MOVE_MODES or (
            view.holding and view.mode in (PlayMode.FREE_KICK_L, PlayMode.FREE_KICK_R)
        )
        if allowed and math.isfinite(x) and math.isfinite(y):
            return ["MOVE", max(-MOVE_BOUNDS[0], min(MOVE_BOUNDS[0], x)), max(-MOVE_BOUNDS[1], min(MOVE_BOUNDS[1], y))]
        return [int(NOOP.type), 0.0, 0.0]
    try:
        kind, power, direction = (tuple(command) + (0.0, 0.0))[:3]
        values = [int(kind), float(power), float(direction)]
    except (TypeError, ValueError):
        return [int(NOOP.type), 0.0, 0.0]
    if not 0 <= values[0] < MOVE or not all(math.isfinite(v) for v in values[1:]):
        return [int(NOOP.type), 0.0, 0.0]
    return values


__all__ = [
    "ACTION_NAMES",
    "ENCODING",
    "ENCODINGS",
    "F64",
    "F64_FIELDS",
    "F64_HEAD",
    "MOVE",
    "OVER",
    "VIEW_FIELDS",
    "MatchConfig",
    "MatchSession",
    "MatchSessionRecord",
    "TeamSeat",
    "command_value",
    "view_f64",
    "view_from_f64",
    "view_from_json",
    "view_json",
]
