"""How a match server is set up: ``ServeOptions`` (the ``[serve]`` table of a server config: names,
mode, deadlines, input limits, endpoints) and ``zenoh_config``, the zenoh config that the server
and the clients open."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import zenoh

from sim.config import ConfigError, from_mapping
from sim.server.protocol import DEFAULT_ENDPOINT, JOIN_GRACE_S

MODES = ("sync", "realtime")

#: zenoh's runtimes (its tokio thread pools) for a process of Touchline's: receiving, accepting links
#: and the network handed over to the application pool (two threads), sending kept on a pool of its
#: own. zenoh's stock runtimes (``ZENOH_RUNTIME="()"``) start a pool each for accepting, receiving
#: (two threads), sending, the network and the application, and a message crosses several of them:
#: on two cores every crossing wakes a sleeping thread. Sending must keep its own pool: with it
#: handed over too, a receiving task that waits for room in a congested outgoing queue holds a thread
#: of the pool the sender needs, and a match under an eavesdropper's replays ran 6x slower
#: (tests/test_server_security.py, 72 s against 12 s). Measured in ``bench/net_speed.py``
#: (``net_1v1_stock_runtime``; docs/PROTOCOL.md, "Speed"). The environment variable is read once,
#: when a process first opens a zenoh session; a ``ZENOH_RUNTIME`` of the user's own wins.
ZENOH_RUNTIME = "(app: (worker_threads: 2), rx: (handover: app), acc: (handover: app), net: (handover: app))"


@dataclass(frozen=True)
class ServeOptions:
    """The ``[serve]`` table of a server config."""

    server: str = "touchline"  #: server name, the second part of every key
    match: str = "match"  #: match name, the third part of every key
    mode: str = "sync"  #: "sync": a cycle runs when every seat acted or the deadline passed; "realtime"
    deadline_ms: float = 1000.0  #: sync mode: the longest wait for an action
    cycle_ms: float = 100.0  #: realtime mode: the cycle length
    max_message_bytes: int = 4096  #: larger action messages and join requests are refused unread
    max_messages_per_cycle: int = 16  #: more signed messages on one seat's key in one cycle are a flood
    join_grace_s: float = JOIN_GRACE_S  #: a join whose liveliness token has not appeared by then is void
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
        if not 0 < self.join_grace_s <= 600:
            problems.append(f"join_grace_s must be > 0 and <= 600, got {self.join_grace_s}")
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

    @property
    def window_ms(self) -> float:
        """How long a cycle waits for actions: the cycle (realtime) or the deadline (sync)."""
        return self.cycle_ms if self.mode == "realtime" else self.deadline_ms


def zenoh_config(
    *, listen: Sequence[str] = (), connect: Sequence[str] = (), mode: str | None = None, file: str | None = None
) -> zenoh.Config:
    """A zenoh config that opens nothing but the given endpoints: multicast scouting off, so no UDP
    socket and nothing off the machine unless an endpoint says so. ``mode`` defaults to "peer"
    when listening and "client" otherwise. With ``file`` (a zenoh JSON5 config: TLS, user/password,
    access control; docs/DEPLOY.md) that file is the base, and only the endpoints given here and
    the mode override it. Before the process's first session opens, it sets ``ZENOH_RUNTIME`` (above)
    unless the environment has one."""
    os.environ.setdefault("ZENOH_RUNTIME", ZENOH_RUNTIME)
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


__all__ = ["MODES", "ZENOH_RUNTIME", "ServeOptions", "zenoh_config"]
