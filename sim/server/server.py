"""The match server: serves a ``Session`` (HFO trials or arena rounds) over zenoh. It declares the
match's keys, answers joins and follows presence through its ``SeatTable``, checks every action
message and answers bad ones on the seat's error key, and runs the cycle loop with its deadlines.
What a session plays sits behind ``Session`` (sim/server/session.py); the wire format is in
sim/server/protocol.py. The Python API is documented in ``sim.server``; the wire protocol in
docs/PROTOCOL.md.
"""

from __future__ import annotations

import hmac
import json
import logging
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence

import numpy as np
import zenoh

from sim.config import ConfigError
from sim.hfo import HFOConfig
from sim.params import ServerParams
from sim.policy import Policy
from sim.server.hfo_session import HFOSession
from sim.server.options import ServeOptions, zenoh_config
from sim.server.protocol import (
    ACT,
    ACTION_FIELDS,
    BUNDLE_ACT,
    BUNDLE_OBS,
    ERR,
    MAC_BYTES,
    MAX_BUNDLE,
    OBS,
    PER_CYCLE,
    PLAYING,
    PROTOCOL_VERSION,
    BadMessage,
    Keys,
    bundle_attachment,
    decode_json,
    end_message,
    error_reply,
    integer_field,
    join_error,
    observation_head,
    sign,
    split_bundle_attachment,
    undeclare_all,
    whole_ms,
)
from sim.server.seats import Reservation, Seat, SeatTable
from sim.server.session import Session

log = logging.getLogger("touchline.server")


class MatchServer:
    """A session served over zenoh (HFO trials or arena rounds); see ``sim.server`` for the API.
    ``config`` is a ``Session``, or an ``HFOConfig`` for an ``HFOSession`` built with ``params`` and
    ``record_trajectories``."""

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
            if len(seats) != config.num_players:
                raise ConfigError(
                    f"{config.offense}v{config.defense} needs {config.num_players} seats, got {len(seats)}"
                )
            config = HFOSession(config, params, record_trajectories=record_trajectories)
        elif params is not None or record_trajectories:
            raise ConfigError(
                "params and record_trajectories build an HFO session from an HFOConfig: give them to the session"
            )
        elif len(seats) != len(config.seats):
            raise ConfigError(f"this {config.kind} session has {len(config.seats)} seat(s), got {len(seats)}")
        self.session = config
        self.options = options or ServeOptions()
        self.keys = Keys(self.options.server, self.options.match)
        self.sink, self.on_trial, self.on_event = sink, on_trial, on_event
        self.keep_records, self.first_trial = keep_records, first_trial
        self._lock = threading.Lock()
        self.seats = SeatTable(config.seats, seats, fallback, lock=self._lock, grace_s=self.options.join_grace_s)
        self.remote_seats = self.seats.remote
        self._session = session
        self._own_session = session is None
        self._acted = threading.Event()  # every connected remote seat has acted this cycle
        self._stop_reason: str | None = None
        self._stop_pipe: tuple[int, int] | None = None  # stop() writes, the waker thread reads (open to close)
        self._open_cycle: tuple[int, int] | None = None  # (trial, cycle) whose actions are accepted
        self._last_cycle: tuple[int, int] = (-1, -1)
        self._actions: list = [None] * len(self.seats.all)
        self._awaited: set[int] = set()  # connected remote seats that have not acted this cycle
        self._watchers = False  # somebody subscribes to the monitor key
        self._declared: list = []
        #: (team, bundle id) -> its publisher and subscriber, while a connected seat is in it
        self._bundles: dict[tuple[str, str], _Bundle] = {}
        #: messages on bundles' action keys that no member signed (by code): counted, never answered
        self.bundle_errors: dict[str, int] = {}
        self.trial = first_trial
        self.cycle = 0
        self.trials_played = 0
        self.started = False
        self._seq = 0  # the sequence number of the latest message on the observation keys
        self._acted_this_trial: set[int] = set()
        #: trial -> the remote seats that had no action of their agent accepted in it (agentless);
        #: only trials that had such seats
        self.agentless: dict[int, list[int]] = {}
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
        for seat in self.remote_seats:
            seat.publisher_obs = session.declare_publisher(keys.observation(seat.index), **PER_CYCLE)
            seat.publisher_error = session.declare_publisher(keys.error(seat.index), express=True)
            self._declared += [
                seat.publisher_obs,
                seat.publisher_error,
                # handed to zenoh-python's callback thread (its default), not run in zenoh's receiving
                # thread: there a flood of copies on the key made the seat late (docs/PROTOCOL.md, "Speed")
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
        if self._stop_pipe is None:
            self._stop_pipe = os.pipe()
            threading.Thread(target=self._wake_on_stop, args=(self._stop_pipe[0],), name="stop", daemon=True).start()
        self.session.warm_up()  # while the agents join
        return self

    def close(self) -> None:
        """Undeclare everything and close the session (a held Python callback otherwise hangs exit)."""
        if self._session is None:
            return
        try:
            self._alive.undeclare()
            for bundle in list(self._bundles.values()):
                bundle.undeclare()
            self._bundles = {}
            undeclare_all(self._declared)
            self._declared = []
        finally:
            if self._own_session:
                self._session.close()
            self._session = None
            if self._stop_pipe is not None:
                pipe, self._stop_pipe = self._stop_pipe, None  # stop() writes nowhere from here on
                os.close(pipe[1])  # the waker reads the end of the pipe and leaves

    def stop(self, reason: str = "stopped") -> None:
        """Ask the session to end after the current cycle; safe from a signal handler and from any
        thread. It takes no lock: a handler runs in the main thread between two of its bytecodes,
        which may be inside ``threading.Event.wait`` or ``clear`` holding that Event's lock, so
        setting the Event there deadlocked the server (a SIGTERM once hung ``touchline serve`` for
        good). The waits are woken by a thread of their own, to which this writes a byte."""
        self._stop_reason = reason
        pipe = self._stop_pipe
        if pipe is not None:
            try:
                os.write(pipe[1], b"s")
            except OSError:  # closed in the meantime: nothing waits any more
                pass

    def _wake_on_stop(self, fd: int) -> None:
        """The waker: on ``stop``'s byte, wake every wait of the match loop."""
        try:
            while os.read(fd, 1):
                if self._stop_reason is not None:
                    self._acted.set()
                    self.seats.changed.set()
        finally:
            os.close(fd)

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
        try:
            self._events.put(json.dumps(event))
        except zenoh.ZError:  # undeclared by close(): a team that leaves as the server closes
            pass
        if self.on_event is not None:
            self.on_event(event)

    def _on_join(self, query: zenoh.Query) -> None:
        try:
            payload = query.payload
            size = 0 if payload is None else len(payload)
            if size > self.options.max_message_bytes:  # refused unread, as a large action is
                raise BadMessage(
                    "too_large",
                    f"join request of {size} bytes refused unread (limit {self.options.max_message_bytes} bytes)",
                )
            reply = self._join(decode_json(payload.to_bytes() if payload is not None else b"null"))
        except BadMessage as error:
            query.reply_err(join_error(error.code, error.detail))
            return
        except Exception as error:  # never let a join crash the queryable
            query.reply_err(join_error("internal", repr(error)))
            return
        query.reply(self.keys.join, reply)

    def _join(self, request) -> str:
        """The join reply for a request: the same text for the same join id while its reservation waits."""
        reservation = self.seats.join(request, self.session)
        with self._lock:
            if reservation.reply is None:
                reservation.reply = json.dumps(self._join_reply(reservation))
            return reservation.reply

    def _join_reply(self, reservation: Reservation) -> dict:
        session, options, seat = self.session, self.options, reservation.seat
        return {
            "protocol": PROTOCOL_VERSION,
            "kind": session.kind,
            "join_id": reservation.join_id,
            "seat": seat.index,
            "team": seat.team,
            "side": "left" if seat.team == "offense" else "right",
            "unum": seat.unum,
            "goalie": seat.goalie,
            **({} if reservation.rejoin else {"key": reservation.key.hex()}),
            "rejoined": reservation.rejoin,
            "liveliness": self.keys.agent_alive(seat.index, reservation.presence),
            "join_grace_s": whole_ms(options.join_grace_s),
            "keys": self.keys.seat_keys(seat.index) | self._bundle_keys(seat.team, reservation.bundle),
            **session.join_fields(seat.index, reservation.action_set, reservation.encoding),
            "mode": options.mode,
            "deadline_ms": whole_ms(options.deadline_ms),
            "cycle_ms": whole_ms(options.cycle_ms),
            "trials": session.trials,
            "max_message_bytes": options.max_message_bytes,
            "max_messages_per_cycle": options.max_messages_per_cycle,
            "trial": self.trial,
            "cycle": self.cycle,
            "seq": self._seq,
            "observation_encoding": reservation.encoding,
        }

    def _bundle_keys(self, team: str, bundle: str) -> dict:
        if not bundle:
            return {}
        observation, action = self.keys.bundle(team, bundle)
        return {"bundle_observation": observation, "bundle_action": action}

    def _bundle_membership(self, seat: Seat, connected: bool) -> None:
        """A seat of a bundle connected (its bundle's keys declared, if they were not) or left (the
        bundle's keys undeclared when it was the last one connected)."""
        if not seat.bundle:
            return
        name = (seat.team, seat.bundle)
        if connected and name not in self._bundles:
            observation, action = self.keys.bundle(*name)
            bundle = _Bundle(*name)
            bundle.publisher = self._session.declare_publisher(observation, **PER_CYCLE)
            bundle.subscriber = self._session.declare_subscriber(action, self._bundle_callback(bundle))
            self._bundles[name] = bundle
        elif not connected and name in self._bundles:
            if not any(s.connected and (s.team, s.bundle) == name for s in self.remote_seats):
                self._bundles.pop(name).undeclare()

    def _on_presence(self, sample: zenoh.Sample) -> None:
        change = self.seats.presence(str(sample.key_expr), sample.kind == zenoh.SampleKind.PUT, self.started)
        if change is None:
            return
        what, seat, detail = change
        if what == "void":  # told on the seat's key, signed with its own key: nobody else can read it as theirs
            self._put_end(
                seat,
                detail.key,
                "join void: its reservation expired or another agent took the seat first; join again",
                presence=detail.presence,
            )
            return
        self._bundle_membership(seat, what == "connected")
        if what == "connected":
            if detail is not None:
                self._put_end(seat, seat.key, "replaced by a rejoin of this seat", presence=detail)
            event = {
                "event": "rejoined" if seat.rejoin else "joined",
                "seat": seat.index,
                "team": seat.team,
                "unum": seat.unum,
                "name": seat.name,
                **({"action_set": seat.action_set} if seat.action_set else {}),
            }
        else:
            with self._lock:
                self._no_longer_awaited(seat.index)
            event = {
                "event": "left",
                "seat": seat.index,
                "team": seat.team,
                "unum": seat.unum,
                "trial": self.trial,
                "cycle": self.cycle,
                "plays": "fallback policy" if seat.fallback is not None else self.session.idle_name,
                "freed": not seat.taken,
            }
        self._emit(event)
        self.seats.changed.set()

    def _no_longer_awaited(self, index: int) -> None:
        """Seat ``index`` acted or left: the cycle waits for it no longer (hold ``_lock``)."""
        if index in self._awaited:
            self._awaited.discard(index)
            if not self._awaited:
                self._acted.set()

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
            "seats": self.seats.rows(),
            "bundle_errors": dict(self.bundle_errors),
        }

    def wait_for_seats(self, timeout: float | None = None) -> bool:
        """Block until every remote seat has an agent (True), or timeout / stop (False)."""
        end = None if timeout is None else time.monotonic() + timeout
        changed = self.seats.changed
        while self._stop_reason is None:
            changed.clear()
            if self.seats.all_connected():
                return True
            left = None if end is None else end - time.monotonic()
            if left is not None and left <= 0:
                return False
            changed.wait(0.5 if left is None else min(left, 0.5))
        return False

    # -- actions from the network ----------------------------------------------------------------
    def _action_callback(self, seat: Seat) -> Callable[[zenoh.Sample], None]:
        """The seat's action subscriber. Checks in this order, cheapest first: the signature's
        presence, size, the signature, replay, flood (none of these decodes the message, and only a
        signed one is ever answered), then the message itself (``_accept``)."""
        limit = self.options.max_message_bytes
        digest, compare = hmac.digest, hmac.compare_digest
        errors = seat.errors

        def on_action(sample: zenoh.Sample) -> None:
            # a flood's cost is this function's: what can be refused without a copy is refused first
            attachment, key = sample.attachment, seat.key
            if attachment is None or not key or len(attachment) != MAC_BYTES:
                errors["unauthenticated"] = errors.get("unauthenticated", 0) + 1
                return
            payload = sample.payload
            if len(payload) > limit:
                errors["too_large"] = errors.get("too_large", 0) + 1
                return
            data, mac = payload.to_bytes(), attachment.to_bytes()
            if not compare(mac, digest(key, ACT + data, "sha256")):
                errors["unauthenticated"] = errors.get("unauthenticated", 0) + 1
                return
            self._signed(seat, data, mac)

        return on_action

    def _signed(self, seat: Seat, data: bytes, mac: bytes) -> None:
        """A message signed with the seat's key: replay and flood checks (still unread), then ``_accept``."""
        errors = seat.errors
        seen = seat.seen_this_cycle
        if mac in seat.accepted_set or mac in seen:  # a message sent again: not the agent's doing
            errors["replayed"] = errors.get("replayed", 0) + 1
            return
        seen.add(mac)
        seat.messages_this_cycle += 1
        most = self.options.max_messages_per_cycle
        if seat.messages_this_cycle > most:
            self._count(seat, "flood")
            if not seat.flood_reported:
                seat.flood_reported = True
                self._send_error(
                    seat,
                    "flood",
                    f"more than {most} signed messages on this seat's action key in one cycle: "
                    "the rest of this cycle's are dropped unread and unanswered",
                )
            return
        try:
            self._accept(seat, data, mac)
        except BadMessage as error:
            self._refuse(seat, error.code, error.detail)
        except Exception as error:  # a bug must not kill the subscriber
            self._refuse(seat, "internal", repr(error))

    def _bundle_callback(self, bundle: _Bundle) -> Callable[[zenoh.Sample], None]:
        """A bundle's action subscriber: one message, one action per listed seat, each part signed by
        its seat (docs/PROTOCOL.md, "Bundles"). Every listed seat must be a connected member of the
        bundle and every MAC right, else nothing of the message is read; then each seat's part goes
        through the seat's own checks (``_signed``) as if it had come on the seat's key."""
        limit, seats, errors = self.options.max_message_bytes, self.seats.all, self.bundle_errors
        digest, compare = hmac.digest, hmac.compare_digest

        def on_bundle(sample: zenoh.Sample) -> None:
            attachment = sample.attachment
            split = split_bundle_attachment(attachment.to_bytes()) if attachment is not None else None
            if split is None or len(split[1]) > 3 * MAX_BUNDLE:  # the seat list: "0,1,...", 2 digits a seat
                errors["unauthenticated"] = errors.get("unauthenticated", 0) + 1
                return
            macs, listed = split
            if len(sample.payload) > limit * len(macs):
                errors["too_large"] = errors.get("too_large", 0) + 1
                return
            try:
                indices = [int(i) for i in listed.split(b",")]
                members = [seats[i] for i in indices if i >= 0]
            except (ValueError, IndexError):
                indices, members = [], []
            if (
                len(members) != len(macs)
                or len(set(indices)) != len(indices)
                or not all(m.connected and m.key and (m.team, m.bundle) == bundle.name for m in members)
            ):
                errors["unauthenticated"] = errors.get("unauthenticated", 0) + 1
                return
            data = sample.payload.to_bytes()
            signed = BUNDLE_ACT + listed + data
            for seat, mac in zip(members, macs, strict=True):
                if not compare(mac, digest(seat.key, signed, "sha256")):
                    for member in members:
                        member.errors["unauthenticated"] = member.errors.get("unauthenticated", 0) + 1
                    return
            parts = data.split(b"\n")
            if len(parts) != len(members):
                for seat in members:
                    self._refuse(
                        seat, "wrong_schema", f"a bundle action lists {len(members)} seats and holds {len(parts)} lines"
                    )
                return
            for seat, part, mac in zip(members, parts, macs, strict=True):
                self._signed(seat, part, mac)

        return on_bundle

    def _accept(self, seat: Seat, payload: bytes, mac: bytes) -> None:
        """A signed action message: decoded, checked and, for the open cycle, kept."""
        message = decode_json(payload)
        if not isinstance(message, dict):
            raise BadMessage("wrong_schema", f"an action message is a JSON object, got {type(message).__name__}")
        missing, unknown = ACTION_FIELDS - message.keys(), message.keys() - ACTION_FIELDS
        if missing or unknown:
            raise BadMessage(
                "wrong_schema",
                "an action message has exactly the fields action, cycle, trial; "
                f"missing: {sorted(missing) or 'none'}, unknown: {sorted(unknown) or 'none'}",
            )
        when = (integer_field(message, "trial"), integer_field(message, "cycle"))
        action = self.session.parse_action(message["action"], seat)
        with self._lock:
            current = self._open_cycle
            if current is None or when != current:
                now = current or self._last_cycle
                # between cycles the last cycle published is closed: an action for it is late
                past = when < now if current is not None else when <= now
                waiting = " (between cycles: that cycle is closed)" if current is None else ""
                raise BadMessage(
                    "past_cycle" if past else "future_cycle",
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
            seat.remember(mac)
            seat.acted = True
            self._acted_this_trial.add(seat.index)
            if self.timing is not None:
                self.timing["action_rtt"].append(time.perf_counter() - self._published_at)
            self._no_longer_awaited(seat.index)

    def _count(self, seat: Seat, code: str) -> int:
        seat.errors[code] = seat.errors.get(code, 0) + 1
        if seat.errors[code] == 1:
            log.warning("seat %d: first %s error", seat.index, code)
        return seat.errors[code]

    def _refuse(self, seat: Seat, code: str, detail: str) -> None:
        self._count(seat, code)
        self._send_error(seat, code, detail)

    def _send_error(self, seat: Seat, code: str, detail: str) -> None:
        """An error reply to the seat's holder, signed with its key (nobody holds it: no reply)."""
        key = seat.key
        if not key:
            return
        trial, cycle = self._open_cycle or self._last_cycle
        data = error_reply(code, detail, seat.index, trial, cycle, seat.errors.get(code, 0))
        seat.publisher_error.put(data, attachment=sign(key, ERR, data))

    def _put_end(self, seat: Seat, key: bytes, reason: str, presence: str | None = None) -> None:
        """An ``end`` message on the seat's observation key, signed with ``key``."""
        with self._lock:
            self._seq += 1
            seq = self._seq
        data = end_message(seq, reason, self.trials_played, presence)
        seat.publisher_obs.put(data, attachment=sign(key, OBS, data))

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
                self.wait_for_seats(self.session.join_wait_s)
            self.started = True
            for trial in range(self.first_trial, self.first_trial + count):
                if self._stop_reason is not None:
                    break
                record = self._play_trial(trial)
                if record is None:
                    break
                self.trials_played += 1
                missing = [s.index for s in self.remote_seats if s.index not in self._acted_this_trial]
                if missing:  # only these: an entry for every trial grew a long-running server ~130 B a trial
                    self.agentless[trial] = missing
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
        """Tell every watcher (events key) and agent (on its observation key) that the match ended:
        watchers first, so that an agent leaving on its end message is never seen to leave mid-match."""
        self._emit({"event": "match_end", "reason": reason, "trials": self.trials_played})
        for seat in self.remote_seats:
            if seat.key:
                self._put_end(seat, seat.key, reason)
        self._wait_for_agents_to_leave(1.0)

    def _wait_for_agents_to_leave(self, timeout: float) -> None:
        end = time.monotonic() + timeout
        changed = self.seats.changed
        while any(seat.connected for seat in self.remote_seats) and time.monotonic() < end:
            changed.clear()
            changed.wait(max(0.0, min(0.1, end - time.monotonic())))

    def _play_trial(self, trial: int):
        session, seats = self.session, self.seats.all
        self.trial, self.cycle = trial, 0
        seed, observations = session.begin(trial)
        self._acted_this_trial = set()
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
            self._actions = [None] * len(self.seats.all)
            self._open_cycle = (trial, cycle) if playing else None
            self._last_cycle = (trial, cycle)
            self._awaited = {seat.index for seat in self.remote_seats if seat.connected} if playing else set()
            self._acted.clear()
            for seat in self.remote_seats:
                seat.messages_this_cycle = 0
                seat.flood_reported = False
                seat.seen_this_cycle = set()
            self._seq += 1
            head = observation_head(self._seq, trial, cycle, status)
        encode = self.session.encode
        self._published_at = time.perf_counter()
        bundled: dict = {}
        bundles = self._bundles
        for seat in self.remote_seats:
            if seat.connected:
                # a bundle declared: its seats go in its message; else (its first seat connected a
                # moment ago) on their own keys, where a bundled client reads them too
                if seat.bundle and (seat.team, seat.bundle) in bundles:
                    bundled.setdefault((seat.team, seat.bundle), []).append(seat)
                    continue
                payload, header = encode(seat, head, seed, observations[seat.index])
                seat.publisher_obs.put(payload, attachment=sign(seat.key, OBS, payload, header) + header)
        for name, members in bundled.items():
            bundle = bundles.get(name)
            if bundle is None:  # its last seat left a moment ago
                continue
            # one message: every seat's part, one after the other; one MAC per seat over the header and its part
            parts, header = self.session.encode_bundle(members, head, seed, observations)
            macs = [sign(seat.key, BUNDLE_OBS, part, header) for seat, part in zip(members, parts, strict=True)]
            try:
                bundle.publisher.put(b"".join(parts), attachment=bundle_attachment(macs, header))
            except zenoh.ZError:  # undeclared in the meantime: its last seat left
                pass

    def _collect(self, observations) -> tuple[list | None, list[int]]:
        """This cycle's actions: local policies in-process while remote agents think, then the
        remote seats' actions, waiting until all arrived or the deadline (sync) / the tick (realtime).
        ``None`` instead of the actions when a seat has none and the session has no idle action."""
        options, session = self.options, self.session
        idle = session.idle_action
        started = time.monotonic()
        actions: list = [None] * len(self.seats.all)
        for seat in self.seats.all:
            if not seat.remote:
                actions[seat.index] = session.act(seat.policy, observations[seat.index])
        if self.remote_seats:
            self.seats.changed.clear()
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
        if self._stop_reason is not None:  # stopped while waiting: nobody was late, the cycle is not played
            return None, []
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
                        f"{options.window_ms:g} ms: {played}",
                    )
            actions[seat.index] = action
        if idle is None and (late or missing):
            if missing:  # nobody to play the seat: wait for its agent to come back, not in a busy loop
                self.seats.changed.wait(options.window_ms / 1000)
            return None, late
        return actions, late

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


class _Bundle:
    """A bundle's keys on the server: its observation publisher and action subscriber."""

    def __init__(self, team: str, bundle: str):
        self.name = (team, bundle)
        self.publisher = self.subscriber = None

    def undeclare(self) -> None:
        undeclare_all(entity for entity in (self.publisher, self.subscriber) if entity is not None)


def serve(config: HFOConfig | Session, seats: Sequence[Policy | None], **kwargs) -> list:
    """Open a server, play the session's trials (rounds), close it; keyword arguments go to ``MatchServer``."""
    with MatchServer(config, seats, **kwargs) as server:
        return server.run()


__all__ = ["MatchServer", "serve"]
