"""The network client: one agent on one seat of a Touchline match server (docs/PROTOCOL.md).

    from agents.client import Client
    import teachers

    with Client(connect=["tcp/127.0.0.1:7450"], team="offense") as client:
        client.join()                       # waits for the server if it is not up yet
        trials = client.play(teachers.make("teacher"))

``play`` calls ``policy.reset(spec, seed)`` at the start of every trial with the seed the server
sends (the one an in-process ``run_trials`` would use), then ``policy.act(observation)`` once a
cycle, until the server ends the match. In an arena seat observations are uint8 frames
(``seat.layout["shape"]``), ``policy.reset(None, seed)`` starts each round and ``policy.act(frame)``
returns an int; ``play(..., mirror=...)`` keeps an ``ArenaMirror`` (agents/client/arena_mirror.py)
in step with the served arena.

``Client(action_set="high")`` (or ``"mid"``) plays a seat in HFO's high-level (mid-level) actions:
``play`` sends what the policy's ``decide`` returns (a ``sim.highlevel.HighLevelPolicy``'s) and the
server plays it from the seat's view, as in-process (docs/PROTOCOL.md, "Action sets");
``action_set_for(policy)`` is the set a policy plays in.

A client holds a liveliness token while it is joined; if it dies the server plays its seat with
no-ops (or a fallback policy) and a new client can take the seat back with ``rejoin=`` (the seat
and key of the join reply, ``client.seat.credentials``). The key never crosses the wire again:
every action is signed with it, and every message from the server is checked against it (forged,
unsigned and replayed messages are dropped and counted in ``client.rejected``).
"""

from __future__ import annotations

import base64
import json
import math
import queue
import re
import secrets
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import zenoh

from sim.actions import NOOP, sanitize
from sim.highlevel import (
    MID_LEVEL_PARAMETERS,
    HighLevelPolicy,
    HighLevelType,
    as_high_level,
    as_mid_level,
    low_level_of,
)
from sim.policy import Policy, SeatSpec
from sim.server import DEFAULT_ENDPOINT, PROTOCOL_VERSION, Keys, zenoh_config
from sim.server.protocol import ACT, ERR, OBS, PER_CYCLE, direct, rejoin_proof, sign, undeclare_all, verify

SEQ = re.compile(rb'"seq": ?(\d+)')
ZENOH_SOURCE = re.compile(r"\s+at /\S+\.rs:\d+\.?")  #: where in zenoh's Rust sources an error was raised


def zenoh_message(error: Exception) -> str:
    """A zenoh error's text without the path of zenoh's own source file."""
    return ZENOH_SOURCE.sub("", str(error)).strip()


class JoinError(RuntimeError):
    """The server refused the join (``code`` names why: docs/PROTOCOL.md, "Joining") or could not
    be reached in time (``code`` None)."""

    def __init__(self, message: str, code: str | None = None):
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class Seat:
    """What the join reply granted."""

    index: int
    team: str
    side: str
    unum: int
    goalie: bool
    key: bytes  #: the seat key: signs every action, checks every message from the server
    spec: SeatSpec | None  #: None for an arena seat and a full match's
    reply: dict
    kind: str = "hfo"  #: "hfo", "arena" or "match" (a full match: ``agents.client.MatchTeamClient``)
    layout: dict | None = None  #: the join reply's observation layout
    arena: dict | None = None  #: arena seats: the served arena (task id, env kwargs, rounds, seed)
    action_set: str = "low"  #: HFO seats: the action set granted ("low", "high", "mid"); "" in an arena

    @property
    def credentials(self) -> dict:
        """What a later client needs to rejoin this seat (``Client(rejoin=...)``): keep it secret."""
        return {"seat": self.index, "key": self.key.hex()}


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


class Follower(Protocol):
    """What ``Client.play`` needs of a mirror of the served arena (``ArenaMirror``)."""

    def reset(self, seed: int) -> None: ...

    def follow(self, message: Message) -> None: ...

    def played(self, cycle: int, action) -> None: ...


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
        rejoin: dict | None = None,
        name: str = "agent",
        wait_s: float = 60.0,
        on_waiting: Callable[[str], None] | None = None,
        observation_encoding: str = "f64",
        action_set: str = "low",
        zenoh_config_file: str | None = None,
        session: zenoh.Session | None = None,
        direct: bool = True,
        bundle: str | None = None,
    ):
        self.connect, self.keys = tuple(connect), Keys(server, match)
        self.request = {
            "protocol": PROTOCOL_VERSION,
            "team": team,
            "role": role,
            "unum": unum,
            "name": name,
            "observation_encoding": observation_encoding,
        }
        if action_set != "low":  # the default is left out: a server without action sets takes the join
            self.request["action_set"] = action_set
        if bundle is not None:  # a team's seats in one message a cycle (``agents.client.Team``)
            self.request["bundle"] = bundle
        self.rejoin = rejoin  #: ``{"seat", "key"}`` of an earlier join: rejoin that seat
        self.wait_s = wait_s
        self.zenoh_config_file = zenoh_config_file  #: a zenoh JSON5 config (TLS, user/password): docs/DEPLOY.md
        self.on_waiting = on_waiting  #: called once if the server is not up yet, with what is awaited
        #: receive observations in zenoh's receiving thread (True), or in zenoh-python's own Python
        #: thread, its default: a team's seats, whose observations go to a thread each anyway, share
        #: one link, and in its receiving thread each would wait for the GIL behind the others' decisions
        self.direct = direct
        #: the zenoh session: opened by ``join`` and closed by ``close``, unless one was given (a team
        #: of seats sharing one session, ``agents.client.Team``), which stays open
        self.session: zenoh.Session | None = session
        self._own_session = session is None
        self.seat: Seat | None = None
        self.errors: deque[dict] = deque(maxlen=100)  #: the latest error replies from the server
        self.error_counts: Counter = Counter()
        #: messages on the seat's keys that were dropped: not signed with the seat key, or replayed
        self.rejected: Counter = Counter()
        self.end_reason = ""
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._server_up = threading.Event()
        self._entities: list = []  # the session's, for as long as it is open
        self._seat_entities: list = []  # the seat's, until it is left
        self._last_seq = -1
        self._key = b""
        self._frame_shape: tuple | None = None  # an arena seat's frame shape (None: an HFO seat)
        self._presence = ""
        self._handler: Callable[[Message], None] | None = None  # play(inline=True)'s
        self._lock_inbox = threading.Lock()
        #: per thread: where ``send_raw`` puts its payloads instead of sending them (a team's bundle
        #: collects its seats' actions into one message)
        self._outbox = threading.local()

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
                    raise JoinError(
                        f"no zenoh endpoint answered at {', '.join(self.connect)}: {zenoh_message(error)}"
                    ) from None
                time.sleep(0.1)

    def _on_server_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._server_up.set()
            return
        self._server_up.clear()
        if self.seat is not None:
            self._deliver(None, b"")  # the server is gone: "server down"

    def join(self, check: Callable[[Seat], None] | None = None) -> Seat:
        """Join (or, with ``rejoin``, rejoin) a seat; waits up to ``wait_s`` for the server to come
        up. ``check(seat)`` runs before the agent declares its presence: if it raises, the client
        leaves without ever holding the seat (its reservation expires) and the error propagates."""
        deadline = time.monotonic() + self.wait_s
        if self.session is None:
            self._open(deadline)
        if not self._entities:
            self._entities.append(
                self.session.liveliness().declare_subscriber(
                    self.keys.server_alive, self._on_server_alive, history=True
                )
            )
        if self.seat is not None:
            self.leave()
        if not self._server_up.wait(max(0.0, deadline - time.monotonic())):
            raise JoinError(f"no Touchline server {self.keys.base} within {self.wait_s:g} s")
        request = dict(self.request, join_id=secrets.token_hex(12))
        if self.rejoin is not None:
            request["seat"] = int(self.rejoin["seat"])
            request["proof"] = rejoin_proof(bytes.fromhex(self.rejoin["key"]), request["join_id"])
        payload = json.dumps(request)
        reply = None
        while reply is None:
            # the join queryable may take a moment to be known after the liveliness token, or a reply
            # may be lost: send the same request again (the same join id gets the same reply)
            for answer in self.session.get(self.keys.join, payload=payload, timeout=2.0):
                if answer.ok is not None:
                    reply = json.loads(answer.ok.payload.to_bytes())
                else:
                    error = json.loads(answer.err.payload.to_bytes())
                    raise JoinError(f"join refused ({error.get('error')}): {error.get('detail')}", error.get("error"))
            if reply is None and time.monotonic() > deadline:
                raise JoinError(f"the server {self.keys.base} did not answer the join")
        self._last_seq = int(reply["seq"])
        key = bytes.fromhex(reply["key"] if "key" in reply else self.rejoin["key"])
        observation = reply["observation"]
        kind = reply.get("kind", "hfo")
        self._frame_shape = tuple(observation["shape"]) if kind == "arena" else None
        if kind != "hfo":  # an arena's frame, a full match's player view: no HFO seat spec
            spec = None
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
            key,
            spec,
            reply,
            kind,
            observation,
            reply.get("arena"),
            "" if kind != "hfo" else reply.get("action_set", "low"),
        )
        self.rejoin = self.seat.credentials
        if check is not None:
            check(self.seat)  # raises before the seat is ours: nothing to undo
        keys = reply["keys"]
        session = self.session
        self._presence = reply["liveliness"].rsplit("/", 1)[-1]
        self._key = key
        # BLOCK: under load zenoh's default (DROP) loses a burst of puts before they leave this process,
        # and a lost action costs the seat a cycle
        self._publisher = session.declare_publisher(keys["action"], **PER_CYCLE)
        self._seat_entities = [
            self._publisher,
            # in zenoh's receiving thread (no hand-off to a Python thread of zenoh's): one fewer per cycle
            session.declare_subscriber(
                keys["observation"], direct(self._on_observation) if self.direct else self._on_observation
            ),
            session.declare_subscriber(keys["error"], self._on_error),
        ]
        # the server's action subscriber known to this session, else the first actions could be lost
        matched = time.monotonic() + min(10.0, max(2.0, deadline - time.monotonic()))
        while not self._publisher.matching_status.matching and time.monotonic() < matched:
            time.sleep(0.001)
        # last: the server counts the seat as ours from now on, and the subscribers are already there
        self._seat_entities.append(session.liveliness().declare_token(reply["liveliness"]))
        return self.seat

    def _on_observation(self, sample: zenoh.Sample) -> None:
        """Runs on zenoh's thread: only messages signed with the seat key and newer than the last one
        reach the inbox, so a forgery or a replay can neither be played nor push a real one aside."""
        payload, attachment = sample.payload.to_bytes(), sample.attachment
        header = verify(self._key, OBS, payload, None if attachment is None else attachment.to_bytes())
        if header is None:
            self.rejected["unsigned" if attachment is None else "bad_mac"] += 1
            return
        found = SEQ.search(header or payload, 0, 64)
        seq = int(found.group(1)) if found else -1
        if seq <= self._last_seq:
            self.rejected["replayed"] += 1
            return
        self._last_seq = seq
        self._deliver(payload, header)

    def _deliver(self, payload: bytes | Message | None, header: bytes) -> None:
        """A verified message (raw, or a ``Message`` already) to the inbox, or straight to the
        player of ``play(inline=True)``."""
        handler = self._handler
        if handler is None:
            with self._lock_inbox:
                handler = self._handler
                if handler is None:
                    self._inbox.put((payload, header))
                    return
        message = self._decode(payload, header)
        if message is not None:
            handler(message)

    def deliver(self, message: Message, seq: int) -> bool:
        """A message verified elsewhere (a team's bundle) to this seat, as if it had come on its
        key; False (dropped) when ``seq`` is not newer than the last one delivered."""
        if seq <= self._last_seq:
            self.rejected["replayed"] += 1
            return False
        self._last_seq = seq
        self._deliver(message, b"")
        return True

    def _on_error(self, sample: zenoh.Sample) -> None:
        payload, attachment = sample.payload.to_bytes(), sample.attachment
        if verify(self._key, ERR, payload, None if attachment is None else attachment.to_bytes()) is None:
            self.rejected["unsigned error" if attachment is None else "bad_mac error"] += 1
            return
        try:
            error = json.loads(payload)
        except ValueError:
            return
        self.errors.append(error)
        self.error_counts[error.get("error")] += 1

    def leave(self) -> None:
        """Leave the seat (the liveliness token goes first: the server sees the seat empty) and
        keep the session, to join again."""
        undeclare_all(self._seat_entities)
        self._seat_entities = []
        self.seat = None
        self._inbox = queue.SimpleQueue()

    def close(self) -> None:
        """Leave and close the session. Closing is required."""
        if self.session is None:
            return
        self.leave()
        undeclare_all(self._entities)
        self._entities = []
        if self._own_session:
            self.session.close()
        self.session = None

    # -- the exchange ---------------------------------------------------------------------------
    def receive(self, timeout: float | None = None) -> Message:
        """The next message for this seat; ``end`` with reason "timeout" if none came in time."""
        while True:
            try:
                raw, header = self._inbox.get(timeout=timeout)
            except queue.Empty:
                return Message("end", reason="timeout")
            message = self._decode(raw, header)
            if message is not None:
                return message

    def _decode(self, raw: bytes | None, header: bytes) -> Message | None:
        """A verified message as a ``Message`` (None: an ``end`` for another connection of the seat)."""
        if isinstance(raw, Message):  # decoded already (a bundle's part: ``deliver``)
            return raw
        if raw is None:
            return Message("end", reason="server down")
        if header:  # the payload is the observation's bytes, the JSON head rides beside it
            data = json.loads(header)
            if self._frame_shape is None:  # encoding "f64": little-endian float64 values
                observation = np.frombuffer(raw, dtype="<f8").astype(np.float64)
                return Message("obs", data["trial"], data["cycle"], data["status"], data["seed"], observation)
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
            if data.get("presence", self._presence) != self._presence:
                return None
            return Message("end", reason=data.get("reason", ""))
        if "obs_f64" in data:  # exact float64 values, little-endian, base64
            observation = np.frombuffer(base64.b64decode(data["obs_f64"]), dtype="<f8").astype(np.float64)
        else:
            observation = np.asarray(data["obs"], dtype=np.float64)
        return Message("obs", data["trial"], data["cycle"], data["status"], data["seed"], observation)

    def send(self, trial: int, cycle: int, action) -> None:
        """Send one body command for (trial, cycle). Numbers go as given (the server clips, as it
        does for local policies); something that is not an action at all goes as NOOP. In an arena
        an action is an int, sent as given: the server answers anything else with an error reply.
        In the high-level set an action is a ``sim.highlevel.HighLevelAction`` (or ``(type, unum)``),
        in the mid-level set a ``MidLevelAction`` (or ``(type, x, y, speed)``); one the seat cannot
        take goes as NOOP."""
        if self.seat.kind == "arena":
            self.send_raw(json.dumps({"trial": trial, "cycle": cycle, "action": _arena_value(action)}).encode())
            return
        if self.seat.action_set in ("high", "mid"):
            value = _behaviour_value(self.seat.action_set, action, self.seat.spec)
            self.send_raw(json.dumps({"trial": trial, "cycle": cycle, "action": value}).encode())
            return
        clean, reason = sanitize(action)
        if reason is None or "clipped" in reason:
            raw = tuple(action) if not isinstance(action, (int, np.integer)) else (action,)
            values = [int(clean.type)] + [float(v) for v in raw[1:3]]
            if not all(math.isfinite(v) for v in values):
                values = [int(NOOP.type), 0.0, 0.0]
        else:
            values = [int(NOOP.type), 0.0, 0.0]
        self.send_raw(json.dumps({"trial": trial, "cycle": cycle, "action": values}).encode())

    def send_raw(self, payload: bytes) -> None:
        """Put ``payload`` on the seat's action key, signed with the seat key (or, while a team's
        bundle collects this thread's actions, into the bundle's message)."""
        collected = getattr(self._outbox, "parts", None)
        if collected is not None:
            collected.append((self, payload))
            return
        self._publisher.put(payload, attachment=sign(self.seat.key, ACT, payload))

    def play(
        self,
        policy: Policy,
        *,
        trials: int | None = None,
        timeout: float | None = None,
        mirror: Follower | None = None,
        inline: bool | None = None,
        on_result: Callable[[dict], None] | None = None,
    ) -> list[dict]:
        """Play with ``policy`` until the match ends (or ``trials`` trials ended here). Returns one
        ``{"trial", "status", "cycles"}`` per trial that ended while connected (arenas add
        ``result``). With ``on_result``, each of those goes to it as its trial ends and none is kept
        (the return is empty): a client of a long served run then grows by nothing per trial.
        With ``mirror`` (arena seats), the mirror follows the served arena.

        ``inline=True`` decides and sends from zenoh's own thread, in the callback that received
        the observation: one thread hand-off fewer per cycle (bench/net_speed.py measures it), but
        zenoh delivers nothing else to this client while the policy thinks, so a policy slower than
        a cycle lags behind in realtime mode instead of skipping to the newest observation.
        ``inline=False`` hands every observation to the calling thread, which acts on the newest
        one only. The default (None): inline in sync mode, handed over in realtime mode."""
        if self.seat is None:
            self.join()
        if inline is None:
            inline = self.seat.reply.get("mode", "sync") == "sync"
        player = _Player(self, policy, trials, mirror, on_result)
        if not inline:
            while not player.done.is_set():
                player.handle(self.receive(timeout))
            return player.results
        with self._lock_inbox:
            self._handler = player.handle
            pending, self._inbox = self._inbox, queue.SimpleQueue()
        try:
            while not player.done.is_set():
                try:
                    raw, header = pending.get_nowait()
                except queue.Empty:
                    break
                message = self._decode(raw, header)
                if message is not None:
                    player.handle(message)
            while not player.done.wait(timeout):
                if player.idle_since(timeout):
                    player.handle(Message("end", reason="timeout"))
        finally:
            with self._lock_inbox:
                self._handler = None
        return player.results


class _Player:
    """``Client.play``'s loop body: one message at a time, from the main thread or zenoh's."""

    def __init__(
        self,
        client: Client,
        policy: Policy,
        trials: int | None,
        mirror: Follower | None,
        on_result: Callable[[dict], None] | None = None,
    ):
        if client.seat is not None and client.seat.action_set == "low":
            policy = low_level_of(policy)  # a high-level policy's actions expanded on the agent's side
        self.client, self.policy, self.trials, self.mirror = client, policy, trials, mirror
        self.decide = _decider(policy, client.seat)
        self.results: list[dict] = []
        self.on_result = self.results.append if on_result is None else on_result
        self.ended = 0  # trials that ended while connected
        self.current = None
        self.done = threading.Event()
        self.last = time.monotonic()
        if trials is not None and trials <= 0:
            self.done.set()

    def idle_since(self, timeout: float | None) -> bool:
        return timeout is not None and time.monotonic() - self.last >= timeout

    def handle(self, message: Message) -> None:
        if self.done.is_set():
            return
        self.last = time.monotonic()
        client, policy, mirror = self.client, self.policy, self.mirror
        if message.kind == "end":
            client.end_reason = message.reason
            self.done.set()
            return
        if message.trial != self.current:
            self.current = message.trial
            if mirror is not None:
                mirror.reset(message.seed)
            policy.reset(client.seat.spec, seed=message.seed)
        if mirror is not None:
            mirror.follow(message)
        if message.status != "IN_GAME":
            result = {"trial": message.trial, "status": message.status, "cycles": message.cycle}
            if message.result is not None:
                result["result"] = message.result
            self.ended += 1
            self.on_result(result)
            if self.trials is not None and self.ended >= self.trials:
                self.done.set()
            return
        if not client._inbox.empty():
            return  # we fell behind: act on the newest observation only
        try:
            action = self.decide(message.observation)
        except Exception as error:  # a broken policy plays NOOP, as a local seat would
            action = ("policy error", str(error))
        if mirror is not None:
            mirror.played(message.cycle, action)
        client.send(message.trial, message.cycle, action)


def action_set_for(policy: Policy) -> str:
    """The action set a policy plays in over the network: ``"high"`` for a
    ``sim.highlevel.HighLevelPolicy`` (its ``decide`` travels, and the server plays it from the
    seat's view, as in-process), ``"low"`` for any other."""
    return "high" if isinstance(policy, HighLevelPolicy) else "low"


def _decider(policy: Policy, seat: Seat | None):
    """What ``play`` asks the policy each cycle: ``act`` in the low-level set and in arenas; in
    the high- and mid-level sets ``decide`` for a policy that has one and no ``act`` of the set
    (a ``HighLevelPolicy``'s ``act`` returns its ``decide`` and keeps ``last``), else ``act``."""
    if seat is None or seat.action_set not in ("high", "mid"):
        return policy.act
    if isinstance(policy, HighLevelPolicy) and seat.action_set == "high":
        return policy.act
    return policy.decide if hasattr(policy, "decide") else policy.act


def _behaviour_value(action_set: str, action, spec: SeatSpec) -> list:
    """A high- or mid-level action as the action message carries it: ``[type]`` or ``[type, unum]``
    (PASS, MARK_PLAYER) with HFO's type numbers, ``[type, x, y, speed]`` with the parameters the
    mid-level type takes; ``["NOOP"]`` for anything the seat cannot take."""
    try:
        if action_set == "high":
            action = as_high_level(action, spec)
            targeted = action.type in (HighLevelType.PASS, HighLevelType.MARK_PLAYER)
            return [int(action.type), action.unum] if targeted else [int(action.type)]
        action = as_mid_level(action)
        return [int(action.type)] + [getattr(action, name) for name in MID_LEVEL_PARAMETERS[action.type]]
    except (ValueError, TypeError):
        return ["NOOP"]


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


__all__ = ["Client", "Follower", "JoinError", "Message", "Seat", "action_set_for"]
