"""Connect any policy to a Touchline match server over zenoh (docs/PROTOCOL.md).

    from agents.client import Client
    import teachers

    with Client(connect=["tcp/127.0.0.1:7450"], team="offense") as client:
        client.join()                       # waits for the server if it is not up yet
        trials = client.play(teachers.make("teacher"))

``play`` calls ``policy.reset(spec, seed)`` at the start of every trial with the seed the server
sends (the one an in-process ``run_trials`` would use), then ``policy.act(observation)`` once a
cycle, until the server ends the match.

The same client plays an arena seat (a server started with an ``[arena]`` table): observations are
uint8 frames (``seat.layout["shape"]``), ``policy.reset(None, seed)`` starts each round and
``policy.act(frame)`` returns an int. A policy that reads the arena's state rather than its frames
(the navigation teachers) plays on an ``ArenaMirror``, a local copy of the served arena that the
client steps with its own actions::

    with Client(connect=["tcp/127.0.0.1:7450"]) as client:
        seat = client.join()
        mirror = ArenaMirror(seat.arena)
        rounds = client.play(arena_teacher("grid-teacher", mirror.env), mirror=mirror)
 ``HFOEnvironment`` is a facade with HFO's Python API
(``connectToServer``, ``getState``, ``act``, ``step``) for porting HFO agents.

A client holds a liveliness token while it is joined; if it dies the server plays its seat with
no-ops (or a fallback policy) and a new client can take the seat back with ``token=`` (the token
of the join reply, ``client.seat.token``).
"""

from __future__ import annotations

import base64
import json
import math
import queue
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import zenoh

from sim.actions import FROM_HFO_ACTION_IDS, NOOP, Action, sanitize
from sim.hfo import Outcome
from sim.policy import Policy, SeatSpec
from sim.server import DEFAULT_ENDPOINT, PROTOCOL_VERSION, Keys, make_arena_env, zenoh_config
from teachers.navigation import GridTeacher, RoomTeacher

#: HFO's status for a server that went away (HFO's other statuses equal ``sim.hfo.Outcome``).
SERVER_DOWN = 5
STATUS_NAMES = {**{outcome.name: int(outcome) for outcome in Outcome}, "SERVER_DOWN": SERVER_DOWN}


class JoinError(RuntimeError):
    """The server refused the join (the message names why) or could not be reached in time."""


@dataclass(frozen=True)
class Seat:
    """What the join reply granted."""

    index: int
    team: str
    side: str
    unum: int
    goalie: bool
    token: str
    spec: SeatSpec | None  #: None for an arena seat
    reply: dict
    kind: str = "hfo"  #: "hfo" or "arena"
    layout: dict | None = None  #: the join reply's observation layout
    arena: dict | None = None  #: arena seats: the served arena (task id, env kwargs, rounds, seed)


@dataclass
class Message:
    """One message from the seat's observation key."""

    kind: str  #: "obs" or "end"
    trial: int = -1
    cycle: int = -1
    status: str = "IN_GAME"
    seed: int = 0
    observation: np.ndarray | None = None
    reason: str = ""
    reward: float = 0.0  #: arenas: the reward of the step that led to this frame
    result: dict | None = None  #: arenas, a round's last message: its outcome, steps, return, score


class Client:
    """One network agent: join a seat, then receive observations and send actions."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        server: str = "touchline",
        match: str = "match",
        team: str | None = None,
        role: str | None = None,
        unum: int | None = None,
        token: str | None = None,
        name: str = "agent",
        wait_s: float = 60.0,
        on_waiting: Callable[[str], None] | None = None,
        observation_encoding: str = "f64-base64",
        zenoh_config_file: str | None = None,
    ):
        self.connect, self.keys = tuple(connect), Keys(server, match)
        self.request = {
            "protocol": PROTOCOL_VERSION,
            "team": team,
            "role": role,
            "unum": unum,
            "token": token,
            "name": name,
            "observation_encoding": observation_encoding,
        }
        self.wait_s = wait_s
        self.zenoh_config_file = zenoh_config_file  #: a zenoh JSON5 config (TLS, user/password): docs/DEPLOY.md
        self.on_waiting = on_waiting  #: called once if the server is not up yet, with what is awaited
        self.session: zenoh.Session | None = None
        self.seat: Seat | None = None
        self.errors: deque[dict] = deque(maxlen=100)  #: the latest error replies from the server
        self.error_counts: Counter = Counter()
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._server_up = threading.Event()
        self._server_gone = False
        self._entities: list = []

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- connecting -----------------------------------------------------------------------------
    def _open(self, deadline: float) -> None:
        while True:
            try:
                self.session = zenoh.open(zenoh_config(connect=self.connect, file=self.zenoh_config_file))
                return
            except zenoh.ZError as error:  # the server's endpoint is not up yet: wait for it
                if self.on_waiting is not None:
                    self.on_waiting(f"no zenoh endpoint at {', '.join(self.connect)} yet")
                    self.on_waiting = None
                if time.monotonic() > deadline:
                    raise JoinError(f"no zenoh endpoint answered at {', '.join(self.connect)}: {error}") from None
                time.sleep(0.1)

    def _on_server_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._server_up.set()
        elif self.seat is not None:
            self._server_gone = True
            self._inbox.put((b'{"type":"end","reason":"server down"}', None))

    def join(self) -> Seat:
        """Join (or, with a token, rejoin) a seat; waits up to ``wait_s`` for the server to come up."""
        deadline = time.monotonic() + self.wait_s
        if self.session is None:
            self._open(deadline)
            self._entities.append(
                self.session.liveliness().declare_subscriber(
                    self.keys.server_alive, self._on_server_alive, history=True
                )
            )
        if not self._server_up.wait(max(0.0, deadline - time.monotonic())):
            raise JoinError(f"no Touchline server {self.keys.base} within {self.wait_s:g} s")
        reply = None
        while reply is None:
            # the join queryable may take a moment to be known after the liveliness token: retry
            for answer in self.session.get(self.keys.join, payload=json.dumps(self.request), timeout=2.0):
                if answer.ok is not None:
                    reply = json.loads(answer.ok.payload.to_bytes())
                else:
                    error = json.loads(answer.err.payload.to_bytes())
                    raise JoinError(f"join refused ({error.get('error')}): {error.get('detail')}")
            if reply is None and time.monotonic() > deadline:
                raise JoinError(f"the server {self.keys.base} did not answer the join")
        observation = reply["observation"]
        kind = reply.get("kind", "hfo")
        if kind == "arena":
            spec = None
            self._frame_shape = tuple(observation["shape"])
        else:
            spec = SeatSpec(
                team=reply["team"],
                unum=reply["unum"],
                goalie=reply["goalie"],
                teammates=observation["teammates"],
                opponents=observation["opponents"],
                features=observation["features"],
                observation_size=observation["size"],
            )
        self.seat = Seat(
            reply["seat"],
            reply["team"],
            reply.get("side", ""),
            reply["unum"],
            reply["goalie"],
            reply["token"],
            spec,
            reply,
            kind,
            observation,
            reply.get("arena"),
        )
        self.request["token"] = reply["token"]
        keys = reply["keys"]
        session = self.session
        self._publisher = session.declare_publisher(keys["action"], express=True)
        self._entities += [
            self._publisher,
            session.declare_subscriber(
                keys["observation"], lambda sample: self._inbox.put((sample.payload.to_bytes(), sample.attachment))
            ),
            session.declare_subscriber(keys["error"], self._on_error),
        ]
        self._token = session.liveliness().declare_token(reply["liveliness"])
        return self.seat

    def _on_error(self, sample: zenoh.Sample) -> None:
        try:
            error = json.loads(sample.payload.to_bytes())
        except ValueError:
            return
        self.errors.append(error)
        self.error_counts[error.get("error")] += 1

    def close(self) -> None:
        """Leave: the liveliness token goes, the server sees the seat empty. Closing is required."""
        if self.session is None:
            return
        token = getattr(self, "_token", None)
        if token is not None:
            token.undeclare()
        for entity in reversed(self._entities):
            try:
                entity.undeclare()
            except Exception:
                pass
        self._entities = []
        self.session.close()
        self.session = None

    # -- the exchange ---------------------------------------------------------------------------
    def receive(self, timeout: float | None = None) -> Message:
        """The next message for this seat; ``end`` with reason "timeout" if none came in time."""
        try:
            raw, attachment = self._inbox.get(timeout=timeout)
        except queue.Empty:
            return Message("end", reason="timeout")
        if attachment is not None:  # an arena frame: the payload is its bytes, the JSON header rides beside it
            data = json.loads(attachment.to_bytes())
            frame = np.frombuffer(raw, dtype=np.uint8).reshape(self._frame_shape)
            return Message(
                "obs",
                data["trial"],
                data["cycle"],
                data["status"],
                data["seed"],
                frame,
                reward=data.get("reward", 0.0),
                result=data.get("result"),
            )
        data = json.loads(raw)
        if data.get("type") == "end":
            return Message("end", reason=data.get("reason", ""))
        if "obs_f64" in data:  # exact float64 values, little-endian, base64
            observation = np.frombuffer(base64.b64decode(data["obs_f64"]), dtype="<f8").astype(np.float64)
        else:
            observation = np.asarray(data["obs"], dtype=np.float64)
        return Message("obs", data["trial"], data["cycle"], data["status"], data["seed"], observation)

    def send(self, trial: int, cycle: int, action) -> None:
        """Send one body command for (trial, cycle). Numbers go as given (the server clips, as it
        does for local policies); something that is not an action at all goes as NOOP. In an arena
        an action is an int, sent as given: the server answers anything else with an error reply."""
        if self.seat.kind == "arena":
            self._publisher.put(
                json.dumps({"trial": trial, "cycle": cycle, "token": self.seat.token, "action": _arena_value(action)})
            )
            return
        clean, reason = sanitize(action)
        if reason is None or "clipped" in reason:
            raw = tuple(action) if not isinstance(action, (int, np.integer)) else (action,)
            values = [int(clean.type)] + [float(v) for v in raw[1:3]]
            if not all(math.isfinite(v) for v in values):
                values = [int(NOOP.type), 0.0, 0.0]
        else:
            values = [int(NOOP.type), 0.0, 0.0]
        self._publisher.put(json.dumps({"trial": trial, "cycle": cycle, "token": self.seat.token, "action": values}))

    def play(
        self,
        policy: Policy,
        *,
        trials: int | None = None,
        timeout: float | None = None,
        mirror: ArenaMirror | None = None,
    ) -> list[dict]:
        """Play with ``policy`` until the match ends (or ``trials`` trials ended here). Returns one
        ``{"trial", "status", "cycles"}`` per trial that ended while connected (arenas add
        ``result``). With ``mirror`` (arena seats), the mirror follows the served arena."""
        if self.seat is None:
            self.join()
        results: list[dict] = []
        current = None
        while trials is None or len(results) < trials:
            message = self.receive(timeout)
            if message.kind == "end":
                self.end_reason = message.reason
                break
            if message.trial != current:
                current = message.trial
                if mirror is not None:
                    mirror.reset(message.seed)
                policy.reset(self.seat.spec, seed=message.seed)
            if mirror is not None:
                mirror.follow(message)
            if message.status != "IN_GAME":
                result = {"trial": message.trial, "status": message.status, "cycles": message.cycle}
                if message.result is not None:
                    result["result"] = message.result
                results.append(result)
                continue
            if not self._inbox.empty():
                continue  # we fell behind: act on the newest observation only
            try:
                action = policy.act(message.observation)
            except Exception as error:  # a broken policy plays NOOP, as a local seat would
                action = ("policy error", str(error))
            if mirror is not None:
                mirror.played(message.cycle, action)
            self.send(message.trial, message.cycle, action)
        return results


def _arena_value(action):
    """An arena action as JSON carries it: integers (numpy's included) as ints, anything else as sent."""
    if isinstance(action, (bool, np.bool_)):
        return bool(action)
    if isinstance(action, (int, np.integer)):
        return int(action)
    if isinstance(action, np.ndarray) and action.size == 1:
        return _arena_value(action.reshape(()).item())
    if isinstance(action, (float, np.floating, str)):
        return float(action) if not isinstance(action, str) else action
    return repr(action)  # not an action at all: the server's error reply names it


class MirrorDiverged(RuntimeError):
    """A frame from the server differs from the mirror's: the two arenas are not the same."""


class ArenaMirror:
    """The served arena, copied on the agent's side for policies that read its state (the navigation
    teachers, which play MASH's oracle and never look at pixels). It is reset with each round's
    seed and stepped with the actions this agent played, by cycle number, so it stays the server's
    arena; every frame that arrives is checked against the mirror's own (``MirrorDiverged``)."""

    def __init__(self, arena: dict):
        self.env = make_arena_env(arena["task"], arena.get("kwargs"))
        self.cycle = 0
        self.actions: dict[int, int] = {}
        self.frame: np.ndarray | None = None

    def reset(self, seed: int) -> None:
        self.frame, _ = self.env.reset(seed=seed)
        self.cycle, self.actions = 0, {}

    def follow(self, message: Message) -> None:
        """Catch up with the server's cycle ``message.cycle`` and check its frame."""
        while self.cycle < message.cycle:
            self.frame = self.env.step(self.actions.pop(self.cycle))[0]
            self.cycle += 1
        if not np.array_equal(self.frame, message.observation):
            raise MirrorDiverged(
                f"trial {message.trial} cycle {message.cycle}: the server's frame is not the "
                "mirror's (another arena version, or an action the server did not play)"
            )

    def played(self, cycle: int, action) -> None:
        self.actions[cycle] = action


#: policies that read an arena's state, built on the arena (its engine or env): ``touchline play
#: --policy grid-teacher`` builds one on an ``ArenaMirror``, ``touchline serve`` on its own arena
ARENA_TEACHERS: dict[str, Callable[[object], Policy]] = {
    "grid-teacher": GridTeacher,
    "room-teacher": RoomTeacher,
    "room-teacher-memoryless": lambda arena: RoomTeacher(arena, memoryless=True),
}


def arena_teacher(name: str, arena) -> Policy:
    """The arena teacher ``name`` (``ARENA_TEACHERS``) built on ``arena``; ``ValueError`` if unknown."""
    if name not in ARENA_TEACHERS:
        raise ValueError(f"unknown arena teacher {name!r}; known: {', '.join(ARENA_TEACHERS)}")
    return ARENA_TEACHERS[name](arena)


class HFOEnvironment:
    """HFO's Python agent API over a Touchline server, for porting HFO agents::

        env = HFOEnvironment(connect=["tcp/127.0.0.1:7450"])
        env.connectToServer(team_name="base_left")
        for episode in range(10):
            status = IN_GAME
            while status == IN_GAME:
                state = env.getState()
                env.act(DASH, 20.0, 0.0)      # HFO's action numbers: CATCH 12, NOOP 13
                status = env.step()

    ``step`` returns HFO's statuses: IN_GAME 0, GOAL 1, CAPTURED_BY_DEFENSE 2, OUT_OF_BOUNDS 3,
    OUT_OF_TIME 4, SERVER_DOWN 5."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        server: str = "touchline",
        match: str = "match",
        wait_s: float = 60.0,
    ):
        self._options = {"connect": connect, "server": server, "match": match, "wait_s": wait_s}
        self.client: Client | None = None
        self._message: Message | None = None
        self._action: Action = NOOP
        self._between_trials = True

    def connectToServer(
        self,
        team_name: str = "base_left",
        play_goalie: bool = False,  # noqa: N802 - HFO's name
        unum: int | None = None,
        token: str | None = None,
    ) -> None:
        team = {"base_left": "offense", "base_right": "defense"}.get(team_name, team_name)
        self.client = Client(
            **self._options,
            team=team,
            role="goalie" if play_goalie else None,
            unum=unum,
            token=token,
            name="hfo-facade",
        )
        self.client.join()

    def _next(self) -> None:
        self._message = self.client.receive()
        self._action = NOOP

    def getState(self) -> np.ndarray:  # noqa: N802
        """The current observation (after a trial ended: the next trial's first)."""
        if self._message is None or self._between_trials:
            self._next()
            self._between_trials = False
        if self._message.kind == "end":
            return np.zeros(self.client.seat.spec.observation_size)
        return self._message.observation

    def act(self, action_type: int, *params: float) -> None:
        """Queue this cycle's command, with HFO's action numbers (DASH 0, TURN 1, TACKLE 2, KICK 3,
        CATCH 12, NOOP 13) and HFO's parameters (DASH power, direction; TURN direction; ...)."""
        kind = FROM_HFO_ACTION_IDS.get(int(action_type))
        if kind is None:
            self._action = NOOP
            return
        if kind.name in ("TURN", "TACKLE", "CATCH"):
            self._action = Action(kind, 0.0, params[0] if params else 0.0)
        else:
            self._action = Action(kind, *(list(params) + [0.0, 0.0])[:2])

    def step(self) -> int:
        """Send the queued command and wait for the next cycle; returns the trial status."""
        if self._message is None or self._between_trials:
            self.getState()
        if self._message.kind == "end":
            return SERVER_DOWN
        self.client.send(self._message.trial, self._message.cycle, self._action)
        self._next()
        if self._message.kind == "end":
            return SERVER_DOWN
        if self._message.status != "IN_GAME":
            self._between_trials = True
        return STATUS_NAMES[self._message.status]

    def getUnum(self) -> int:  # noqa: N802
        return self.client.seat.unum

    def getNumTeammates(self) -> int:  # noqa: N802
        return self.client.seat.spec.teammates

    def getNumOpponents(self) -> int:  # noqa: N802
        return self.client.seat.spec.opponents

    @staticmethod
    def statusToString(status: int) -> str:  # noqa: N802
        return {value: name for name, value in STATUS_NAMES.items()}.get(status, f"unknown status {status}")

    def close(self) -> None:
        if self.client is not None:
            self.client.close()


#: HFO's constants, for ported agents (``from agents.client import DASH, IN_GAME, ...``)
IN_GAME, GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME = (int(o) for o in Outcome)
DASH, TURN, TACKLE, KICK, CATCH, HFO_NOOP = 0, 1, 2, 3, 12, 13

__all__ = [
    "ARENA_TEACHERS",
    "ArenaMirror",
    "Client",
    "HFOEnvironment",
    "JoinError",
    "Message",
    "MirrorDiverged",
    "SERVER_DOWN",
    "Seat",
    "arena_teacher",
]
