"""The match server's machinery, shared by every kind of session: zenoh keys, the join handshake,
liveliness, deadlines, input checking and error replies, the cycle loop. What a session plays (HFO
trials, arena rounds) sits behind ``Session`` (sim/server/hfo_session.py, sim/server/arena_session.py).
The Python API is documented in ``sim.server``; the wire protocol in docs/PROTOCOL.md.
"""

from __future__ import annotations

import hmac
import json
import logging
import secrets
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import zenoh

from sim.config import ConfigError, from_mapping
from sim.hfo import HFOConfig
from sim.params import ServerParams
from sim.policy import Policy

PROTOCOL_VERSION = 1
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7450"
KEY_ROOT = "touchline"
MODES = ("sync", "realtime")
JOIN_GRACE_S = 10.0  #: a joined agent whose liveliness token has not appeared by then loses the seat
PLAYING = "IN_GAME"  #: the status of every cycle but a trial's (or round's) last, in every kind of session
ACTION_FIELDS = {"trial", "cycle", "token", "action"}

log = logging.getLogger("touchline.server")


# -- configuration --------------------------------------------------------------------------------
@dataclass(frozen=True)
class ServeOptions:
    """The ``[serve]`` table of a server config."""

    server: str = "touchline"  #: server name, the second part of every key
    match: str = "match"  #: match name, the third part of every key
    mode: str = "sync"  #: "sync": a cycle runs when every seat acted or the deadline passed; "realtime"
    deadline_ms: float = 1000.0  #: sync mode: the longest wait for an action
    cycle_ms: float = 100.0  #: realtime mode: the cycle length
    max_message_bytes: int = 4096  #: larger action messages are refused unread
    max_messages_per_cycle: int = 16  #: more messages on one seat's key in one cycle are a flood
    listen: tuple = (DEFAULT_ENDPOINT,)  #: zenoh endpoints to listen on
    connect: tuple = ()  #: zenoh endpoints (routers, peers) to connect to
    zenoh_config: str = ""  #: a zenoh JSON5 config file to start from (TLS, authentication, access control)

    def __post_init__(self):
        problems = []
        for name in ("server", "match"):
            value = getattr(self, name)
            if not value or any(c in value for c in "/*$?#@ ") or not value.isprintable():
                problems.append(f"{name} must be a non-empty name without / * $ ? # @ or spaces, got {value!r}")
        if self.mode not in MODES:
            problems.append(f"mode must be one of {MODES}, got {self.mode!r}")
        if not self.deadline_ms > 0 or not self.cycle_ms > 0:
            problems.append("deadline_ms and cycle_ms must be > 0")
        if self.max_message_bytes < 64 or self.max_messages_per_cycle < 1:
            problems.append("max_message_bytes must be >= 64 and max_messages_per_cycle >= 1")
        for name in ("listen", "connect"):
            value = getattr(self, name)
            if isinstance(value, str) or not all(isinstance(v, str) and "/" in v for v in value):
                problems.append(f"{name} must be a list of zenoh endpoints like 'tcp/127.0.0.1:7450'")
        if problems:
            raise ConfigError("[serve] " + "; ".join(problems))
        object.__setattr__(self, "listen", tuple(self.listen))
        object.__setattr__(self, "connect", tuple(self.connect))

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[serve]") -> ServeOptions:
        return from_mapping(cls, values, where)

    def replace(self, **changes) -> ServeOptions:
        values = asdict(self)
        values.update({key: value for key, value in changes.items() if value is not None})
        return ServeOptions(**values)


def zenoh_config(
    *, listen: Sequence[str] = (), connect: Sequence[str] = (), mode: str | None = None, file: str | None = None
) -> zenoh.Config:
    """A zenoh config that opens nothing but the given endpoints: multicast scouting off, so no UDP
    socket and nothing off the machine unless an endpoint says so. ``mode`` defaults to "peer"
    when listening and "client" otherwise. With ``file`` (a zenoh JSON5 config: TLS, user/password,
    access control; docs/DEPLOY.md) that file is the base, and only the endpoints given here and
    the mode override it."""
    if file:
        try:
            config = zenoh.Config.from_file(str(file))
        except Exception as error:
            raise ConfigError(f"zenoh config {file}: {error}") from None
    else:
        config = zenoh.Config()
        config.insert_json5("scouting/multicast/enabled", "false")
    if mode or not file:
        config.insert_json5("mode", json.dumps(mode or ("peer" if listen else "client")))
    if listen or not file:
        config.insert_json5("listen/endpoints", json.dumps(list(listen)))
    if connect or not file:
        config.insert_json5("connect/endpoints", json.dumps(list(connect)))
    return config


class Keys:
    """The key expressions of one match (docs/PROTOCOL.md, "Keys")."""

    def __init__(self, server: str, match: str):
        self.base = f"{KEY_ROOT}/{server}/{match}"
        self.join = f"{self.base}/join"
        self.status = f"{self.base}/status"
        self.events = f"{self.base}/events"
        self.monitor = f"{self.base}/monitor"
        self.server_alive = f"{self.base}/alive/server"
        self.agents_alive = f"{self.base}/alive/agent"

    def seat(self, index: int) -> str:
        return f"{self.base}/seat/{index}"

    def observation(self, index: int) -> str:
        return f"{self.seat(index)}/obs"

    def action(self, index: int) -> str:
        return f"{self.seat(index)}/act"

    def error(self, index: int) -> str:
        return f"{self.seat(index)}/error"

    def agent_alive(self, index: int, presence: str) -> str:
        return f"{self.agents_alive}/{index}/{presence}"


# -- input checking ---------------------------------------------------------------------------------
class BadMessage(Exception):
    """An action message the server refuses; ``code`` is the machine-readable error name."""

    def __init__(self, code: str, detail: str):
        super().__init__(detail)
        self.code = code
        self.detail = detail


def _reject_constant(name: str):
    raise BadMessage("not_finite", f"{name} is not a number JSON allows (NaN and infinities are refused)")


def decode_json(payload: bytes) -> object:
    """Parse a message: bytes that are not UTF-8 JSON raise ``BadMessage('not_json')``."""
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as error:
        raise BadMessage("not_json", f"message is not UTF-8 text: {error}") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except BadMessage:
        raise
    except (ValueError, RecursionError) as error:
        raise BadMessage("not_json", f"message is not JSON: {error}") from None


def _integer(message: dict, name: str) -> int:
    value = message[name]
    if isinstance(value, bool) or not isinstance(value, int):
        raise BadMessage("wrong_type", f"'{name}' must be an integer, got {type(value).__name__} {value!r:.40}")
    return value


# -- what a server serves ------------------------------------------------------------------------
@dataclass(frozen=True)
class SeatInfo:
    """Who a seat plays, as the join reply and the status say it."""

    team: str
    unum: int
    goalie: bool = False


class Session:
    """The game behind a ``MatchServer``: everything the server does not share between HFO trials
    and arena rounds. The server owns seats, tokens, liveliness, deadlines and error replies; a
    session owns the game, how an observation goes on the wire, what an action is and what a trial
    (round) leaves behind. Subclasses: ``HFOSession``, ``ArenaSession``."""

    kind = "session"  #: "hfo" or "arena": the join reply's ``kind``
    seats: Sequence[SeatInfo] = ()
    teams: tuple[str, ...] = ()  #: what a join request may name as its team
    trials = 0  #: trials (rounds) ``run()`` plays by default
    #: what a seat without an action plays; ``None``: the cycle is not played but sent again
    idle_action: object = None
    idle_name = "nothing"  #: ``idle_action`` in error replies and events

    def encoding(self, requested) -> tuple[str, bool]:
        """The observation encoding granted for a join request's ``observation_encoding`` (raise
        ``BadMessage`` to refuse it), and whether the seat's observations are binary."""
        raise NotImplementedError

    def join_fields(self, index: int) -> dict:
        """The session's part of the join reply for seat ``index``: at least ``observation`` (the
        layout) and ``actions``."""
        raise NotImplementedError

    def begin(self, trial: int) -> tuple[int, list]:
        """Start trial ``trial``: its seed and every seat's first observation."""
        raise NotImplementedError

    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        """Reset a local (or fallback) policy of seat ``index`` for the trial seeded ``seed``."""
        raise NotImplementedError

    def act(self, policy: Policy, observation) -> object:
        """A local policy's action, as ``step`` takes it."""
        raise NotImplementedError

    def parse_action(self, value) -> object:
        """A network action message's ``action`` field, as ``step`` takes it; ``BadMessage`` if invalid."""
        raise NotImplementedError

    def step(self, actions: list) -> tuple[list, str, object]:
        """Play one cycle: the observations after it, the status (``PLAYING`` or the outcome's name)
        and the cycle's events (for the sink and the monitor)."""
        raise NotImplementedError

    def publish(self, seat: _Seat, head: str, seed: int, observation) -> None:
        """Put one observation message on ``seat.publisher_obs``. ``head`` is the message's start,
        ``{"type":"obs","trial":T,"cycle":C,"status":"S","seed":`` (the seed is the session's to add)."""
        raise NotImplementedError

    def record(self, trial: int, seed: int):
        """What the trial that just ended leaves: an object with ``summary() -> dict``."""
        raise NotImplementedError

    def cycle_record(self, trial: int, cycle: int, status: str, events, actions: list, late: list[int]) -> dict:
        """The sink's and the monitor's record of the cycle just played (arrays as numpy arrays)."""
        raise NotImplementedError


# -- seats ------------------------------------------------------------------------------------------
@dataclass
class _Seat:
    index: int
    team: str
    unum: int
    goalie: bool
    policy: Policy | None  #: local seats
    fallback: Policy | None = None
    token: str = ""
    presence: str = ""
    name: str = ""
    taken: bool = False
    joined_at: float = 0.0
    rejoin: bool = False
    connected: bool = False
    errors: dict = field(default_factory=dict)
    late: int = 0
    messages_this_cycle: int = 0
    flood_reported: bool = False
    publisher_obs: object = None
    publisher_error: object = None
    binary: bool = False  #: the session sends this seat's observations in its binary encoding

    @property
    def remote(self) -> bool:
        return self.policy is None


class MatchServer:
    """A session served over zenoh (HFO trials or arena rounds); see ``sim.server`` for the API."""

    def __init__(
        self,
        config: HFOConfig | Session,
        seats: Sequence[Policy | None],
        *,
        params: ServerParams | None = None,
        options: ServeOptions | None = None,
        fallback: dict[int, Policy] | None = None,
        sink: Callable[[dict], None] | None = None,
        on_trial: Callable[[object], None] | None = None,
        on_event: Callable[[dict], None] | None = None,
        record_trajectories: bool = False,
        timing: bool = False,
        keep_records: bool = True,
        first_trial: int = 0,
        session: zenoh.Session | None = None,
    ):
        if isinstance(config, HFOConfig):
            from sim.server.hfo_session import HFOSession

            if len(seats) != config.num_players:
                raise ConfigError(
                    f"{config.offense}v{config.defense} needs {config.num_players} seats, got {len(seats)}"
                )
            session_ = HFOSession(config, params, record_trajectories=record_trajectories)
            self.config = config
        else:
            session_ = config
            self.config = getattr(session_, "config", None)
            if len(seats) != len(session_.seats):
                raise ConfigError(f"this {session_.kind} session has {len(session_.seats)} seat(s), got {len(seats)}")
        self.session = session_
        self.game = getattr(session_, "game", None)  #: the HFOGame of an HFO session
        self.options = options or ServeOptions()
        self.keys = Keys(self.options.server, self.options.match)
        self.sink, self.on_trial, self.on_event = sink, on_trial, on_event
        self.record_trajectories, self.keep_records, self.first_trial = record_trajectories, keep_records, first_trial
        self.seats = [
            _Seat(i, info.team, info.unum, info.goalie, policy)
            for i, (info, policy) in enumerate(zip(session_.seats, seats, strict=True))
        ]
        for index, policy in (fallback or {}).items():
            self.seats[index].fallback = policy
        self.remote_seats = [seat for seat in self.seats if seat.remote]
        self._session = session
        self._own_session = session is None
        self._lock = threading.Lock()
        self._acted = threading.Event()  # every connected remote seat has acted this cycle
        self._seats_changed = threading.Event()
        self._stop_reason: str | None = None
        self._open_cycle: tuple[int, int] | None = None  # (trial, cycle) whose actions are accepted
        self._last_cycle: tuple[int, int] = (-1, -1)
        self._actions: list = [None] * len(self.seats)
        self._awaited: set[int] = set()  # connected remote seats that have not acted this cycle
        self._watchers = False  # somebody subscribes to the monitor key
        self._declared: list = []
        self.trial = first_trial
        self.cycle = 0
        self.trials_played = 0
        self.started = False
        #: with ``timing=True``: seconds from publishing an observation to each accepted action
        #: (bounded), and the main loop's seconds spent waiting for agents and stepping the game
        self.timing = {"action_rtt": deque(maxlen=200_000), "wait": 0.0, "step": 0.0, "cycles": 0} if timing else None
        self._published_at = 0.0

    # -- lifecycle ------------------------------------------------------------------------------
    def __enter__(self) -> MatchServer:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    def open(self) -> MatchServer:
        """Open the zenoh session (unless one was given) and declare every key."""
        if self._session is None:
            self._session = zenoh.open(
                zenoh_config(
                    listen=self.options.listen, connect=self.options.connect, file=self.options.zenoh_config or None
                )
            )
        session, keys = self._session, self.keys
        express = {"express": True, "congestion_control": zenoh.CongestionControl.BLOCK}
        for seat in self.remote_seats:
            seat.publisher_obs = session.declare_publisher(keys.observation(seat.index), **express)
            seat.publisher_error = session.declare_publisher(keys.error(seat.index), express=True)
            self._declared += [
                seat.publisher_obs,
                seat.publisher_error,
                session.declare_subscriber(keys.action(seat.index), self._action_callback(seat)),
            ]
        self._events = session.declare_publisher(keys.events)
        self._monitor = session.declare_publisher(keys.monitor, express=True)
        self._declared += [
            self._events,
            self._monitor,
            self._monitor.declare_matching_listener(self._on_matching),
            session.declare_queryable(keys.join, self._on_join),
            session.declare_queryable(keys.status, self._on_status),
            session.liveliness().declare_subscriber(f"{keys.agents_alive}/**", self._on_presence, history=True),
        ]
        self._alive = session.liveliness().declare_token(keys.server_alive)
        return self

    def close(self) -> None:
        """Undeclare everything and close the session (a held Python callback otherwise hangs exit)."""
        if self._session is None:
            return
        try:
            self._alive.undeclare()
            for entity in reversed(self._declared):
                try:
                    entity.undeclare()
                except Exception:  # already gone with its publisher
                    pass
            self._declared = []
        finally:
            if self._own_session:
                self._session.close()
            self._session = None

    def stop(self, reason: str = "stopped") -> None:
        """Ask the session to end after the current cycle (safe from signal handlers and threads)."""
        self._stop_reason = reason
        self._acted.set()
        self._seats_changed.set()

    @property
    def stop_reason(self) -> str | None:
        """Why ``stop`` was called (None while the session runs or after it ended normally)."""
        return self._stop_reason

    @property
    def endpoints(self) -> tuple[str, ...]:
        return self.options.listen

    # -- joining and presence --------------------------------------------------------------------
    def _emit(self, event: dict) -> None:
        log.info("%s", event)
        self._events.put(json.dumps(event))
        if self.on_event is not None:
            self.on_event(event)

    def _on_join(self, query: zenoh.Query) -> None:
        try:
            request = decode_json(query.payload.to_bytes() if query.payload is not None else b"{}")
            reply = self._join(request)
        except BadMessage as error:
            query.reply_err(json.dumps({"error": error.code, "detail": error.detail}))
            return
        except Exception as error:  # never let a join crash the queryable
            query.reply_err(json.dumps({"error": "internal", "detail": repr(error)}))
            return
        query.reply(self.keys.join, json.dumps(reply))

    def _join(self, request) -> dict:
        if not isinstance(request, dict):
            raise BadMessage("wrong_schema", "a join request is a JSON object")
        version = request.get("protocol")
        if version != PROTOCOL_VERSION:
            raise BadMessage(
                "protocol_version", f"this server speaks protocol {PROTOCOL_VERSION}, the join asked for {version!r}"
            )
        team, role, unum, token = (request.get(k) for k in ("team", "role", "unum", "token"))
        name = str(request.get("name", ""))[:64]
        session = self.session
        encoding, binary = session.encoding(request.get("observation_encoding"))
        if team not in (None, *session.teams):
            raise BadMessage(
                "wrong_schema",
                f"team must be {' or '.join(map(repr, session.teams))} in this "
                f"{session.kind} session, got {team!r:.40}",
            )
        if role not in (None, "player", "goalie", "any"):
            raise BadMessage("wrong_schema", f"role must be 'player', 'goalie' or 'any', got {role!r:.40}")
        if unum is not None and (isinstance(unum, bool) or not isinstance(unum, int)):
            raise BadMessage("wrong_type", f"unum must be an integer, got {unum!r:.40}")
        with self._lock:
            if token is not None:
                seat = next(
                    (
                        s
                        for s in self.remote_seats
                        if s.token and isinstance(token, str) and hmac.compare_digest(s.token, token)
                    ),
                    None,
                )
                if seat is None:
                    raise BadMessage("bad_token", "no seat holds this token (tokens are valid for one server run)")
                rejoin = True
            else:
                now = time.monotonic()
                for s in self.remote_seats:  # a join whose agent never showed up frees its seat again
                    if s.taken and not s.connected and not self.started and now - s.joined_at > JOIN_GRACE_S:
                        s.taken, s.token = False, ""
                free = [
                    s
                    for s in self.remote_seats
                    if not s.taken
                    and (team is None or s.team == team)
                    and (role in (None, "any") or s.goalie == (role == "goalie"))
                ]
                if not free:
                    wanted = " ".join(str(v) for v in (team, role) if v) or "any"
                    raise BadMessage(
                        "no_seat",
                        f"no free remote seat for {wanted}; remote seats: "
                        + ", ".join(
                            f"{s.team} {s.unum}{' (goalie)' if s.goalie else ''}{' taken' if s.taken else ''}"
                            for s in self.remote_seats
                        ),
                    )
                seat = next((s for s in free if s.unum == unum), free[0])
                seat.token = secrets.token_hex(16)
                rejoin = False
            # the seat counts as connected once the agent's liveliness token appears: the agent
            # declares it after its subscribers, so observations published from then on reach it
            seat.presence = secrets.token_hex(8)
            seat.taken, seat.rejoin, seat.joined_at = True, rejoin, time.monotonic()
            seat.name = name or seat.name
            seat.binary = binary
        keys = self.keys
        return {
            "protocol": PROTOCOL_VERSION,
            "kind": session.kind,
            "seat": seat.index,
            "team": seat.team,
            "side": "left" if seat.team == "offense" else "right",
            "unum": seat.unum,
            "goalie": seat.goalie,
            "token": seat.token,
            "rejoined": rejoin,
            "liveliness": keys.agent_alive(seat.index, seat.presence),
            "keys": {
                "observation": keys.observation(seat.index),
                "action": keys.action(seat.index),
                "error": keys.error(seat.index),
                "events": keys.events,
                "monitor": keys.monitor,
                "server_alive": keys.server_alive,
            },
            **session.join_fields(seat.index),
            "mode": self.options.mode,
            "deadline_ms": self.options.deadline_ms,
            "cycle_ms": self.options.cycle_ms,
            "trials": session.trials,
            "max_message_bytes": self.options.max_message_bytes,
            "trial": self.trial,
            "cycle": self.cycle,
            "observation_encoding": encoding,
        }

    def _on_presence(self, sample: zenoh.Sample) -> None:
        parts = str(sample.key_expr).rsplit("/", 2)
        if len(parts) != 3:
            return
        try:
            seat = self.seats[int(parts[1])]
        except (ValueError, IndexError):
            return
        if not seat.remote or seat.presence != parts[2]:
            return  # a stranger's token, or an old connection that a rejoin replaced
        if sample.kind == zenoh.SampleKind.PUT:
            with self._lock:
                seat.connected = True
            self._emit(
                {
                    "event": "rejoined" if seat.rejoin else "joined",
                    "seat": seat.index,
                    "team": seat.team,
                    "unum": seat.unum,
                    "name": seat.name,
                }
            )
            self._seats_changed.set()
            return
        with self._lock:
            if not seat.connected:
                return
            seat.connected = False
            if not self.started:
                seat.taken = False  # before the match a seat whose agent left is free again
                seat.token = ""
            if seat.index in self._awaited:
                self._awaited.discard(seat.index)
                if not self._awaited:
                    self._acted.set()
        fallback = "fallback policy" if seat.fallback is not None else self.session.idle_name
        self._emit(
            {
                "event": "left",
                "seat": seat.index,
                "team": seat.team,
                "unum": seat.unum,
                "trial": self.trial,
                "cycle": self.cycle,
                "plays": fallback,
            }
        )
        self._seats_changed.set()

    def _on_matching(self, status: zenoh.MatchingStatus) -> None:
        self._watchers = status.matching

    def _on_status(self, query: zenoh.Query) -> None:
        query.reply(self.keys.status, json.dumps(self.status()))

    def status(self) -> dict:
        return {
            "protocol": PROTOCOL_VERSION,
            "server": self.options.server,
            "match": self.options.match,
            "mode": self.options.mode,
            "trial": self.trial,
            "cycle": self.cycle,
            "started": self.started,
            "trials_played": self.trials_played,
            "seats": [
                {
                    "seat": s.index,
                    "team": s.team,
                    "unum": s.unum,
                    "goalie": s.goalie,
                    "remote": s.remote,
                    "taken": s.taken,
                    "connected": s.connected,
                    "name": s.name,
                    "late": s.late,
                    "errors": dict(s.errors),
                }
                for s in self.seats
            ],
        }

    def wait_for_seats(self, timeout: float | None = None) -> bool:
        """Block until every remote seat has an agent (True), or timeout / stop (False)."""
        end = None if timeout is None else time.monotonic() + timeout
        while self._stop_reason is None:
            self._seats_changed.clear()
            if all(seat.connected for seat in self.remote_seats):
                return True
            left = None if end is None else end - time.monotonic()
            if left is not None and left <= 0:
                return False
            self._seats_changed.wait(0.5 if left is None else min(left, 0.5))
        return False

    # -- actions from the network ----------------------------------------------------------------
    def _action_callback(self, seat: _Seat) -> Callable[[zenoh.Sample], None]:
        def on_action(sample: zenoh.Sample) -> None:
            try:
                self._accept(seat, sample)
            except BadMessage as error:
                if seat.messages_this_cycle > self.options.max_messages_per_cycle:
                    self._count(seat, error.code)  # flooding: counted, not answered
                else:
                    self._refuse(seat, error.code, error.detail)
            except Exception as error:  # a bug must not kill the subscriber
                self._refuse(seat, "internal", repr(error))

        return on_action

    def _accept(self, seat: _Seat, sample: zenoh.Sample) -> None:
        # cheap checks first: a huge message or a flood costs no parsing
        size = len(sample.payload)
        if size > self.options.max_message_bytes:
            raise BadMessage(
                "too_large",
                f"action message of {size} bytes refused unread (limit {self.options.max_message_bytes} bytes)",
            )
        payload = sample.payload.to_bytes()
        seat.messages_this_cycle += 1
        if seat.messages_this_cycle > self.options.max_messages_per_cycle:
            self._count(seat, "flood")
            if not seat.flood_reported:
                seat.flood_reported = True
                self._send_error(
                    seat,
                    "flood",
                    f"more than {self.options.max_messages_per_cycle} messages on "
                    "this seat's action key in one cycle: the rest of this cycle's are dropped unread "
                    "and unanswered, except those that carry the seat's token",
                )
            # the seat's own action still gets through someone else's flood (a substring test, no parsing)
            if not seat.token or seat.token.encode() not in payload:
                return
        message = decode_json(payload)
        if not isinstance(message, dict):
            raise BadMessage("wrong_schema", f"an action message is a JSON object, got {type(message).__name__}")
        missing = ACTION_FIELDS - message.keys()
        if "token" in missing:
            raise BadMessage("missing_token", "the action has no 'token': send the token the join reply gave")
        token = message["token"]
        if not isinstance(token, str) or not seat.token or not hmac.compare_digest(token, seat.token):
            owner = next(
                (
                    s
                    for s in self.remote_seats
                    if isinstance(token, str) and s.token and hmac.compare_digest(token, s.token)
                ),
                None,
            )
            if owner is not None:
                self._count(seat, "wrong_seat")
                self._refuse(
                    owner,
                    "wrong_seat",
                    f"seat {owner.index}'s token was sent on seat {seat.index}'s "
                    f"action key: acting for another seat is refused",
                )
                return
            raise BadMessage("bad_token", f"the token is not seat {seat.index}'s")
        unknown = message.keys() - ACTION_FIELDS
        if missing or unknown:
            raise BadMessage(
                "wrong_schema",
                "an action message has exactly the fields action, cycle, token, "
                f"trial; missing: {sorted(missing) or 'none'}, unknown: {sorted(unknown) or 'none'}",
            )
        when = (_integer(message, "trial"), _integer(message, "cycle"))
        action = self.session.parse_action(message["action"])
        with self._lock:
            current = self._open_cycle
            if current is None or when != current:
                now = current or self._last_cycle
                code = "past_cycle" if when < now else "future_cycle"
                waiting = " (between cycles)" if current is None else ""
                raise BadMessage(
                    code,
                    f"action for trial {when[0]} cycle {when[1]} refused: the server is at trial "
                    f"{now[0]} cycle {now[1]}{waiting}",
                )
            if self._actions[seat.index] is not None:
                raise BadMessage(
                    "duplicate",
                    f"seat {seat.index} already acted in cycle {when[1]}: one body "
                    "command per cycle, the first one counts",
                )
            self._actions[seat.index] = action
            if self.timing is not None:
                self.timing["action_rtt"].append(time.perf_counter() - self._published_at)
            if seat.index in self._awaited:
                self._awaited.discard(seat.index)
                if not self._awaited:
                    self._acted.set()

    def _count(self, seat: _Seat, code: str) -> int:
        seat.errors[code] = seat.errors.get(code, 0) + 1
        if seat.errors[code] == 1:
            log.warning("seat %d: first %s error", seat.index, code)
        return seat.errors[code]

    def _refuse(self, seat: _Seat, code: str, detail: str) -> None:
        self._count(seat, code)
        self._send_error(seat, code, detail)

    def _send_error(self, seat: _Seat, code: str, detail: str) -> None:
        trial, cycle = self._open_cycle or self._last_cycle
        seat.publisher_error.put(
            json.dumps(
                {
                    "error": code,
                    "detail": detail,
                    "seat": seat.index,
                    "trial": trial,
                    "cycle": cycle,
                    "count": seat.errors.get(code, 0),
                }
            )
        )

    # -- the match loop --------------------------------------------------------------------------
    def run(self, trials: int | None = None, *, end_match: bool = True) -> list:
        """Wait for the remote seats, play the trials, tell the agents the match is over (unless
        ``end_match=False``: more ``run`` calls follow, e.g. with another ``first_trial``)."""
        if self._session is None:
            self.open()
        count = self.session.trials if trials is None else trials
        records = []
        reason = "match over"
        finished = False
        try:
            if self.remote_seats and not self.started:
                self._emit({"event": "waiting", "seats": [s.index for s in self.remote_seats if not s.connected]})
                self.wait_for_seats()
            self.started = True
            for trial in range(self.first_trial, self.first_trial + count):
                if self._stop_reason is not None:
                    break
                record = self._play_trial(trial)
                if record is None:
                    break
                self.trials_played += 1
                if self.keep_records:
                    records.append(record)
                self._emit({"event": "trial_end", **record.summary()})
                if self.on_trial is not None:
                    self.on_trial(record)
            finished = True
        finally:
            if not (finished and not end_match and self._stop_reason is None):
                self._end_match(self._stop_reason or reason)
        return records

    def _end_match(self, reason: str) -> None:
        """Tell every agent (on its observation key) and watcher (events key) that the match ended."""
        end = json.dumps({"type": "end", "reason": reason, "trials": self.trials_played})
        for seat in self.remote_seats:
            seat.publisher_obs.put(end)
        self._emit({"event": "match_end", "reason": reason, "trials": self.trials_played})
        self._wait_for_agents_to_leave(1.0)

    def _wait_for_agents_to_leave(self, timeout: float) -> None:
        end = time.monotonic() + timeout
        while any(seat.connected for seat in self.remote_seats) and time.monotonic() < end:
            self._seats_changed.clear()
            self._seats_changed.wait(max(0.0, min(0.1, end - time.monotonic())))

    def _play_trial(self, trial: int):
        session, seats = self.session, self.seats
        self.trial, self.cycle = trial, 0
        seed, observations = session.begin(trial)
        for seat in seats:
            for policy in (seat.policy, seat.fallback):
                if policy is not None:
                    session.reset_policy(policy, seat.index, seed)
        status = PLAYING
        cycle = 0
        while True:
            self._publish_observations(trial, cycle, status, seed, observations)
            if status != PLAYING:
                break
            actions, late = self._collect(observations)
            if self._stop_reason is not None:
                return None
            if actions is None:
                continue  # a seat without an action in a session that has no idle action: the cycle again
            if self.timing is None:
                observations, status, events = session.step(actions)
            else:
                stepped = time.perf_counter()
                observations, status, events = session.step(actions)
                self.timing["step"] += time.perf_counter() - stepped
                self.timing["cycles"] += 1
            cycle += 1
            self.cycle = cycle
            if self.sink is not None or self._watchers:
                self._cycle_record(trial, cycle, status, events, actions, late)
        return session.record(trial, seed)

    def _publish_observations(self, trial: int, cycle: int, status: str, seed: int, observations) -> None:
        playing = status == PLAYING
        with self._lock:
            self._actions = [None] * len(self.seats)
            self._open_cycle = (trial, cycle) if playing else None
            self._last_cycle = (trial, cycle)
            self._awaited = {seat.index for seat in self.remote_seats if seat.connected} if playing else set()
            self._acted.clear()
            for seat in self.remote_seats:
                seat.messages_this_cycle = 0
                seat.flood_reported = False
        # formatted by hand: this is the per-cycle hot path
        head = f'{{"type":"obs","trial":{trial},"cycle":{cycle},"status":"{status}","seed":'
        publish = self.session.publish
        self._published_at = time.perf_counter()
        for seat in self.remote_seats:
            if seat.connected:
                publish(seat, head, seed, observations[seat.index])

    def _collect(self, observations) -> tuple[list | None, list[int]]:
        """This cycle's actions: local policies in-process while remote agents think, then the
        remote seats' actions, waiting until all arrived or the deadline (sync) / the tick (realtime).
        ``None`` instead of the actions when a seat has none and the session has no idle action."""
        options, session = self.options, self.session
        idle = session.idle_action
        started = time.monotonic()
        actions: list = [None] * len(self.seats)
        for seat in self.seats:
            if not seat.remote:
                actions[seat.index] = session.act(seat.policy, observations[seat.index])
        if self.remote_seats:
            self._seats_changed.clear()
            if options.mode == "realtime":
                end = started + options.cycle_ms / 1000
                while self._stop_reason is None and (left := end - time.monotonic()) > 0:
                    time.sleep(left)
            elif self._awaited:
                waited = time.perf_counter()
                self._acted.wait(options.deadline_ms / 1000)
                if self.timing is not None:
                    self.timing["wait"] += time.perf_counter() - waited
        with self._lock:
            received = self._actions
            self._open_cycle = None
        late = []
        missing = False
        for seat in self.remote_seats:
            action = received[seat.index]
            if action is None:
                if not seat.connected:
                    policy = seat.fallback
                    action = idle if policy is None else session.act(policy, observations[seat.index])
                    missing = missing or action is None
                else:
                    action = idle
                    late.append(seat.index)
                    seat.late += 1
                    self._count(seat, "late")
                    played = (
                        f"{session.idle_name} was played"
                        if idle is not None
                        else "the cycle was not played and its observation is sent again"
                    )
                    self._send_error(
                        seat,
                        "late",
                        f"no action for trial {self.trial} cycle {self.cycle} within "
                        f"{self._window_ms():g} ms: {played}",
                    )
            actions[seat.index] = action
        if idle is None and (late or missing):
            if missing:  # nobody to play the seat: wait for its agent to come back, not in a busy loop
                self._seats_changed.wait(self._window_ms() / 1000)
            return None, late
        return actions, late

    def _window_ms(self) -> float:
        return self.options.cycle_ms if self.options.mode == "realtime" else self.options.deadline_ms

    def _cycle_record(self, trial, cycle, status, events, actions, late) -> None:
        record = self.session.cycle_record(trial, cycle, status, events, actions, late)
        if self.sink is not None:
            self.sink(record)
        if self._watchers:
            self._monitor.put(
                json.dumps(
                    {key: value.tolist() if isinstance(value, np.ndarray) else value for key, value in record.items()}
                )
            )


def serve(config: HFOConfig | Session, seats: Sequence[Policy | None], **kwargs) -> list:
    """Open a server, play the session's trials (rounds), close it; keyword arguments go to ``MatchServer``."""
    with MatchServer(config, seats, **kwargs) as server:
        return server.run()


__all__ = [
    "DEFAULT_ENDPOINT",
    "PLAYING",
    "PROTOCOL_VERSION",
    "BadMessage",
    "Keys",
    "MatchServer",
    "SeatInfo",
    "ServeOptions",
    "Session",
    "decode_json",
    "serve",
    "zenoh_config",
]
