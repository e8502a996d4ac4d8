"""A full-match team client: one team of a served full match (``sim.server.MatchSession``) played
from one process over one zenoh session, all of its seats in one bundle, as a RoboCup team is one
program.

    from agents.client import MatchTeamClient
    from teachers.teams import make_team

    with MatchTeamClient(connect=["tcp/127.0.0.1:7450"], side="left") as client:
        client.join()                           # every seat of the left team, unum 1..n
        results = client.play(make_team("formation"))

Each cycle the server sends the team one message with every seat's ``PlayerView`` (docs/PROTOCOL.md,
"Full matches"; by default each view as one block of float64 values, ``observation_encoding="f64"``,
or ``"json"``, the view as a JSON object); the client rebuilds the views, calls the team's
``act(views)`` once for all of them (in zenoh's receiving thread, in the callback that received
the message) and answers with one message holding every seat's command. At each match's first
message the team is reset with ``reset(side, players, seed)``, the seed the server sends (the one
``play_match`` gives that team), so a served match between two clients is ``play_match``'s match.
A team is any object with ``reset(side, players, seed)`` and ``act(views) -> commands``
(``sim.match_game.Team``).
"""

from __future__ import annotations

import hmac
import json
import secrets
import threading
import time
from collections import Counter
from collections.abc import Callable, Sequence

import numpy as np
import zenoh

from agents.client.network import Client, JoinError, Message, Seat
from sim.match import LEFT, RIGHT
from sim.server import DEFAULT_ENDPOINT, Keys
from sim.server.match_session import ENCODINGS, F64, command_value, view_from_f64, view_from_json
from sim.server.protocol import (
    BUNDLE_ACT,
    BUNDLE_OBS,
    PER_CYCLE,
    bundle_attachment,
    direct,
    sign,
    split_bundle_attachment,
    undeclare_all,
)


class MatchSeatClient(Client):
    """One seat of a full match: a ``Client`` whose observations carry the seat's view instead of a
    vector (``Message.observation``: with ``observation_encoding="json"`` the JSON object, which
    ``view_from_json`` makes a ``PlayerView``; with ``"f64"`` the block of float64 values, which
    ``view_from_f64`` makes one). ``MatchTeamClient`` joins one per seat; alone (without a bundle) its observations come
    on the seat's own key and it answers with ``send_raw``."""

    def _decode(self, raw, header):
        if isinstance(raw, bytes) and not header and b'"view"' in raw[:4096]:
            data = json.loads(raw)
            if "view" in data:
                return Message("obs", data["trial"], data["cycle"], data["status"], data["seed"], data["view"])
        return super()._decode(raw, header)


class MatchTeamClient:
    """Every seat of ``side`` ("left" or "right") in a served full match, in one bundle."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        side: str,
        server: str = "touchline",
        match: str = "match",
        name: str = "team",
        wait_s: float = 60.0,
        zenoh_config_file: str | None = None,
        on_waiting: Callable[[str], None] | None = None,
        observation_encoding: str = F64,
    ):
        """``observation_encoding``: how the views come, ``"f64"`` (one float64 block per view,
        ~10 us to rebuild a view) or ``"json"`` (~65 us); the views are the same to the bit."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        if observation_encoding not in ENCODINGS:
            raise ValueError(f"observation_encoding must be one of {ENCODINGS}, got {observation_encoding!r}")
        self.encoding = observation_encoding
        self.connect, self.side, self.name = tuple(connect), side, name
        self._options = {"server": server, "match": match, "wait_s": wait_s, "zenoh_config_file": zenoh_config_file}
        self.on_waiting = on_waiting
        self.bundle_id = secrets.token_hex(12)
        self._keys = Keys(server, match)
        self.clients: list[MatchSeatClient] = []
        self._by_seat: dict[int, MatchSeatClient] = {}
        self._entities: list = []
        self._publisher = None
        self._team = None
        self._trial: int | None = None
        self._lock = threading.Lock()
        self.players = 0  #: the seats of this side (the join reply's ``match.players``)
        self.rejected: Counter = Counter()  #: bundle messages or parts dropped: unsigned, malformed, replayed
        self.results: list[dict] = []  #: one per match that ended while connected
        self.errors: list[str] = []  #: what the team raised, once per kind of error
        self.cycles = 0  #: cycles this client acted in

    def __enter__(self) -> MatchTeamClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def seats(self) -> list[Seat]:
        return [client.seat for client in self.clients]

    def join(self) -> list[Seat]:
        """Join every seat of the side (unum 1 first: its join reply says how many there are), all
        with this client's bundle id; the bundle's keys are ready before the last seat's liveliness
        token starts the match."""
        if self.clients:
            raise RuntimeError("this team has joined already")
        unum = 1
        while True:
            shared = self.clients[0].session if self.clients else None
            client = MatchSeatClient(
                self.connect,
                team=self.side,
                unum=unum,
                name=f"{self.name}/{unum}",
                session=shared,
                direct=False,
                observation_encoding=self.encoding,
                bundle=self.bundle_id,
                on_waiting=self.on_waiting if not self.clients else None,
                **self._options,
            )
            self.clients.append(client)

            def checked(seat: Seat, c: MatchSeatClient = client) -> None:
                if seat.kind != "match":
                    raise JoinError(f"this server plays {seat.kind!r}, not a full match", "wrong_kind")
                if seat.unum != c.request["unum"]:
                    raise JoinError(
                        f"seat of unum {c.request['unum']} taken: the server gave unum {seat.unum}", "no_seat"
                    )
                counts = seat.reply["match"]["players"]
                self.players = counts[0 if self.side == "left" else 1]
                self._by_seat[seat.index] = c
                if seat.unum == self.players:  # the last seat: the bundle ready before its token
                    self._open_bundle(c)

            client.join(check=checked)
            if unum >= self.players:
                return self.seats
            unum += 1

    def _open_bundle(self, client: Client) -> None:
        observation, action = self._keys.bundle(self.side, self.bundle_id)
        session = client.session
        self._publisher = session.declare_publisher(action, **PER_CYCLE)
        self._entities = [self._publisher, session.declare_subscriber(observation, direct(self._on_bundle))]
        deadline = time.monotonic() + 10.0
        while not self._publisher.matching_status.matching:
            if time.monotonic() > deadline:
                raise JoinError(f"the server did not declare the bundle's action key {action} within 10 s")
            time.sleep(0.001)

    def _on_bundle(self, sample: zenoh.Sample) -> None:
        """A bundle observation, in zenoh's receiving thread: each part checked with its seat's key,
        the views rebuilt, the team asked once, one action message back."""
        team = self._team
        if team is None:
            return
        attachment = sample.attachment
        split = split_bundle_attachment(attachment.to_bytes()) if attachment is not None else None
        if split is None:
            self.rejected["malformed"] += 1
            return
        macs, header = split
        try:
            head = json.loads(header)
            seats, sizes = [int(n) for n in head["seats"]], [int(n) for n in head["sizes"]]
            seed, seq = int(head["seed"]), int(head["seq"])
            trial, cycle, status = head["trial"], head["cycle"], head["status"]
            if not len(seats) == len(sizes) == len(macs):
                raise ValueError("lengths")
        except (ValueError, KeyError, TypeError):
            self.rejected["malformed"] += 1
            return
        data = sample.payload.to_bytes()
        f64 = self.encoding == F64
        if f64:  # every part's float64 values, in one array (its parts' arrays are views of it)
            if len(data) % 8 or any(size % 8 for size in sizes):
                self.rejected["malformed"] += 1
                return
            numbers = np.frombuffer(data, dtype="<f8").astype(np.float64)
        members, views = [], []
        offset = 0
        for index, size, mac in zip(seats, sizes, macs, strict=True):
            part = data[offset : offset + size]
            start, offset = offset, offset + size
            client = self._by_seat.get(index)
            if client is None or client.seat is None:
                continue
            if not hmac.compare_digest(mac, sign(client.seat.key, BUNDLE_OBS, part, header)):
                client.rejected["bad_mac"] += 1
                continue
            if seq <= client._last_seq:
                client.rejected["replayed"] += 1
                continue
            client._last_seq = seq
            try:
                views.append(
                    view_from_f64(numbers[start // 8 : offset // 8]) if f64 else view_from_json(json.loads(part))
                )
            except (ValueError, KeyError, TypeError):
                self.rejected["malformed"] += 1
                continue
            members.append(client)
        if not members:
            return
        with self._lock:
            if trial != self._trial:
                self._trial = trial
                team.reset(LEFT if self.side == "left" else RIGHT, self.players, seed)
            if status != "IN_GAME":
                self.results.append(
                    {"trial": trial, "status": status, "cycles": cycle, "score": head.get("score"), "seed": seed}
                )
                return
            try:
                commands = list(team.act(views))
            except Exception as error:  # a broken team plays NOOP for the cycle, as in-process
                if len(self.errors) < 10:
                    self.errors.append(f"{type(error).__name__}: {error}")
                commands = []
            lines = [
                json.dumps(
                    {
                        "trial": trial,
                        "cycle": cycle,
                        "action": command_value(commands[k] if k < len(commands) else None, view),
                    },
                    separators=(",", ":"),
                ).encode()
                for k, view in enumerate(views)
            ]
            self.cycles += 1
        listed = ",".join(str(client.seat.index) for client in members).encode()
        payload = b"\n".join(lines)
        macs = [sign(client.seat.key, BUNDLE_ACT, payload, listed) for client in members]
        self._publisher.put(payload, attachment=bundle_attachment(macs, listed))

    def play(self, team, *, timeout: float | None = None) -> list[dict]:
        """Play ``team`` on every seat until the match ends (the server's ``end``, or the server
        gone); one ``{"trial", "status", "cycles", "score", "seed"}`` per match that ended here."""
        if not self.clients:
            self.join()
        self._team = team
        first = self.clients[0]
        while True:
            message = first.receive(timeout)
            if message.kind == "end":
                first.end_reason = message.reason
                break
            self.rejected["on_seat_key"] += 1  # an observation on the seat's own key: the bundle was not there yet
        self._team = None
        return self.results

    @property
    def end_reason(self) -> str:
        return self.clients[0].end_reason if self.clients else ""

    def late(self) -> int:
        """``late`` errors the server sent this team's seats."""
        return sum(client.error_counts.get("late", 0) for client in self.clients)

    def error_counts(self) -> Counter:
        total: Counter = Counter()
        for client in self.clients:
            total.update(client.error_counts)
        return total

    def close(self) -> None:
        undeclare_all(self._entities)
        self._entities = []
        for client in reversed(self.clients):
            client.close()
        self.clients = []
        self._by_seat = {}


__all__ = ["MatchSeatClient", "MatchTeamClient"]
