"""A team client: several seats of one team played from one process over one zenoh session, as a
RoboCup team is one program.

    from agents.client import Team
    import teachers

    with Team(connect=["tcp/127.0.0.1:7450"], team="defense", roles=["goalie", "player", "player"]) as team:
        team.join()                         # one seat per role, in order
        results = team.play([teachers.make("goalie"), teachers.make("defender"), teachers.make("defender")])

Each seat is an ordinary ``Client`` (its own join, seat key, signatures and keys: docs/PROTOCOL.md);
what they share is the process and the zenoh session, so a cycle of the team costs one process's
wake-ups instead of one per seat, and zenoh's one link carries every seat's messages. Each seat
decides in a thread of its own, on the newest observation handed to it (``Client.play(inline=False)``):
deciding in zenoh's receiving thread, the default of a single seat in sync mode, made a 4v4 team
several times slower (bench/net_speed.py; docs/PROTOCOL.md, "Speed").
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

from agents.client.network import Client, Seat
from sim.policy import Policy
from sim.server import DEFAULT_ENDPOINT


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

    def __enter__(self) -> Team:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def join(self, check: Callable[[int, Seat], None] | None = None) -> list[Seat]:
        """Join one seat per role; the first client opens the session the others share.
        ``check(number, seat)`` runs before each seat is taken, as ``Client.join``'s ``check``."""
        if self.clients:
            raise RuntimeError("this team has joined already")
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
                **self._options,
            )
            self.clients.append(client)
            client.join(check=None if check is None else lambda seat, n=number: check(n, seat))
        return [client.seat for client in self.clients]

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
        here: every seat decides in its own thread. ``on_result(i, result)``, called from seat
        ``i``'s thread, takes the results instead of the returned lists (which are then empty)."""
        inline = bool(inline)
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
        for client in reversed(self.clients):
            client.close()
        self.clients = []


__all__ = ["Team"]
