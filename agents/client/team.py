"""A team client: several seats of one team played from one process over one zenoh session, as a
RoboCup team is one program.

    from agents.client import Team
    import teachers

    with Team(connect=["tcp/127.0.0.1:7450"], team="defense", roles=["goalie", "player", "player"]) as team:
        team.join()                         # one seat per role, in order
        results = team.play([teachers.make("goalie"), teachers.make("defender"), teachers.make("defender")])

Each seat is an ordinary ``Client`` (its own join, seat key, signatures and keys: docs/PROTOCOL.md);
what they share is the process and the zenoh session. With ``bundle=True`` (the default for two
seats or more) the seats join as one bundle: the server sends the team one observation message a
cycle, every seat's vector in it, and the team sends one action message back, each part signed
with its seat's key (docs/PROTOCOL.md, "Bundles"); every seat decides in turn in the callback that
received the bundle. With ``bundle=False`` each seat gets its own messages and decides in a thread
of its own, on the newest observation handed to it (``Client.play(inline=False)``): deciding in
zenoh's receiving thread there made a 4v4 team several times slower (bench/net_speed.py;
docs/PROTOCOL.md, "Speed").
"""

from __future__ import annotations

import hmac
import json
import secrets
import threading
import time
from collections.abc import Callable, Sequence

import numpy as np
import zenoh

from agents.client.network import Client, JoinError, Message, Seat
from sim.policy import Policy
from sim.server import DEFAULT_ENDPOINT, Keys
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


class Team:
    """Several seats of ``team``, one per entry of ``roles`` (``"goalie"``, ``"player"``, ``"any"``
    or None: any seat of the team), joined in that order over one zenoh session; ``action_sets``:
    each seat's action set (default all ``"low"``; ``agents.client.action_set_for(policy)``)."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        team: str,
        roles: Sequence[str | None],
        server: str = "touchline",
        match: str = "match",
        name: str = "team",
        wait_s: float = 60.0,
        zenoh_config_file: str | None = None,
        observation_encoding: str = "f64",
        action_sets: Sequence[str] | None = None,
        on_waiting=None,
        bundle: bool | None = None,
    ):
        if not roles:
            raise ValueError("a team plays at least one seat: give one role per seat")
        if action_sets is not None and len(action_sets) != len(roles):
            raise ValueError(f"one action set per seat: {len(roles)} role(s), {len(action_sets)} action set(s)")
        self.connect, self.team, self.roles = tuple(connect), team, list(roles)
        #: each seat's action set ("low", "high", "mid": ``Client``'s ``action_set``)
        self.action_sets = list(action_sets) if action_sets is not None else ["low"] * len(self.roles)
        self._options = {
            "server": server,
            "match": match,
            "wait_s": wait_s,
            "zenoh_config_file": zenoh_config_file,
            "observation_encoding": observation_encoding,
        }
        self.name, self.on_waiting = name, on_waiting
        self.clients: list[Client] = []
        #: one observation and one action message a cycle for all seats (None: with two seats or more)
        self.bundle = (len(self.roles) > 1 and observation_encoding == "f64") if bundle is None else bundle
        if self.bundle and observation_encoding != "f64":
            raise ValueError("a bundle carries observations in the 'f64' encoding only")
        self.bundle_id = secrets.token_hex(12) if self.bundle else None
        self._keys = Keys(server, match)
        self._bundle_entities: list = []
        self._by_seat: dict[int, Client] = {}
        self.rejected = 0  #: bundle messages dropped: not signed by a seat of this team, or malformed

    def __enter__(self) -> Team:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def join(self, check: Callable[[int, Seat], None] | None = None) -> list[Seat]:
        """Join one seat per role; the first client opens the session the others share.
        ``check(number, seat)`` runs before each seat is taken, as ``Client.join``'s ``check``."""
        if self.clients:
            raise RuntimeError("this team has joined already")
        last = len(self.roles) - 1
        for number, role in enumerate(self.roles):
            shared = self.clients[0].session if self.clients else None
            client = Client(
                self.connect,
                team=self.team,
                role=role,
                name=f"{self.name}/{number}",
                session=shared,
                action_set=self.action_sets[number],
                direct=False,  # each seat decides in a thread of its own: zenoh's Python thread hands over
                on_waiting=self.on_waiting if not self.clients else None,
                bundle=self.bundle_id,
                **self._options,
            )
            self.clients.append(client)

            def checked(seat: Seat, n: int = number, c: Client = client) -> None:
                if check is not None:
                    check(n, seat)
                self._by_seat[seat.index] = c  # before its token: the bundle may carry it from then on
                if self.bundle and n == last:  # before the last token starts the match: the bundle is ready
                    self._open_bundle(c)

            client.join(check=checked)
        return [client.seat for client in self.clients]

    def _open_bundle(self, client: Client) -> None:
        """Subscribe to the bundle's observations and wait until the server listens on its action key
        (it declares the bundle's keys when the bundle's first seat connects)."""
        observation, action = self._keys.bundle(self.team, self.bundle_id)
        session = client.session
        self._publisher = session.declare_publisher(action, **PER_CYCLE)
        self._bundle_entities = [self._publisher, session.declare_subscriber(observation, direct(self._on_bundle))]
        deadline = time.monotonic() + 10.0
        while not self._publisher.matching_status.matching:
            if time.monotonic() > deadline:
                raise JoinError(
                    f"the server did not declare the bundle's action key {action} within 10 s (under access "
                    "control the team's user needs its bundle keys, docs/DEPLOY.md; or play without a bundle: "
                    "touchline play --no-bundle)"
                )
            time.sleep(0.001)

    def _on_bundle(self, sample: zenoh.Sample) -> None:
        """A bundle's observation message, in zenoh's receiving thread: each seat of this team
        verifies its own part, decides and puts its action into one message, sent once."""
        attachment = sample.attachment
        split = split_bundle_attachment(attachment.to_bytes()) if attachment is not None else None
        if split is None:
            self.rejected += 1
            return
        macs, header = split
        try:
            head = json.loads(header)
            seats, sizes = [int(n) for n in head["seats"]], [int(n) for n in head["sizes"]]
            seeds, seq = head["seed"], int(head["seq"])
            trial, cycle, status = head["trial"], head["cycle"], head["status"]
            if not len(seats) == len(seeds) == len(sizes) == len(macs):
                raise ValueError("lengths")
        except (ValueError, KeyError, TypeError):
            self.rejected += 1
            return
        data = sample.payload.to_bytes()
        collected: list = []
        offset = 0
        for index, seed, size, mac in zip(seats, seeds, sizes, macs, strict=True):
            part = data[offset : offset + 8 * size]
            offset += 8 * size
            client = self._by_seat.get(index)
            if client is None:
                continue  # a seat of the bundle this team does not hold
            if not hmac.compare_digest(mac, sign(client.seat.key, BUNDLE_OBS, part, header)):
                client.rejected["bad_mac"] += 1
                continue
            observation = np.frombuffer(part, dtype="<f8").astype(np.float64)
            message = Message("obs", trial, cycle, status, seed, observation)
            client._outbox.parts = collected
            try:
                client.deliver(message, seq)
            finally:
                client._outbox.parts = None
        if not collected:
            return
        listed = ",".join(str(client.seat.index) for client, _ in collected).encode()
        payload = b"\n".join(part for _, part in collected)
        macs = [sign(client.seat.key, BUNDLE_ACT, payload, listed) for client, _ in collected]
        self._publisher.put(payload, attachment=bundle_attachment(macs, listed))

    @property
    def seats(self) -> list[Seat]:
        return [client.seat for client in self.clients]

    def play(
        self,
        policies: Sequence[Policy],
        *,
        trials: int | None = None,
        timeout: float | None = None,
        inline: bool | None = None,
        on_result: Callable[[int, dict], None] | None = None,
    ) -> list[list[dict]]:
        """Play seat ``i`` with ``policies[i]`` until the match ends; each seat's trial results, as
        ``Client.play`` returns them. ``inline`` as for ``Client.play``; None (the default) is False
        here: every seat decides in its own thread (in a bundle every seat decides in zenoh's
        thread, in turn, whatever ``inline`` says). ``on_result(i, result)``, called from seat
        ``i``'s thread (or zenoh's), takes the results instead of the returned lists (which are
        then empty)."""
        inline = True if self.bundle else bool(inline)
        if len(policies) != len(self.roles):
            raise ValueError(f"this team plays {len(self.roles)} seat(s), got {len(policies)} policies")
        if not self.clients:
            self.join()
        results: list[list[dict]] = [[] for _ in self.clients]
        failures: list[BaseException] = []

        def seat(number: int) -> None:
            try:
                results[number] = self.clients[number].play(
                    policies[number],
                    trials=trials,
                    timeout=timeout,
                    inline=inline,
                    on_result=None if on_result is None else lambda result: on_result(number, result),
                )
            except BaseException as error:  # re-raised in the calling thread
                failures.append(error)

        threads = [threading.Thread(target=seat, args=(n,), daemon=True) for n in range(1, len(self.clients))]
        for thread in threads:
            thread.start()
        seat(0)
        for thread in threads:
            thread.join()
        if failures:
            raise failures[0]
        return results

    def close(self) -> None:
        """Leave every seat; the session goes last, with the client that opened it."""
        undeclare_all(self._bundle_entities)
        self._bundle_entities = []
        for client in reversed(self.clients):
            client.close()
        self.clients = []


__all__ = ["Team"]
