"""What a match server serves: the ``Session`` interface (the game behind the server) and
``SeatInfo`` (who a seat plays). ``HFOSession`` (sim/server/hfo_session.py), ``ArenaSession``
(sim/server/arena_session.py) and ``MatchSession`` (sim/server/match_session.py, full matches)
implement it; the server (sim/server/server.py) talks to a session through these methods only."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from sim.policy import Policy
from sim.server.protocol import BadMessage


@dataclass(frozen=True)
class SeatInfo:
    """Who a seat plays, as the join reply and the status say it."""

    team: str
    unum: int
    goalie: bool = False


class SeatChannel(Protocol):
    """What a session sees of a remote seat when it encodes the seat's observation."""

    index: int  #: the seat's index
    encoding: str  #: the observation encoding granted to the seat (``Session.encoding``)
    action_set: str  #: the action set granted to the seat (``Session.action_set``; "" where a session has one)
    publisher_obs: object  #: the zenoh publisher of the seat's observation key


class Session(ABC):
    """The game behind a ``MatchServer``: everything the server does not share between HFO trials
    and arena rounds. The server owns seats, tokens, liveliness, deadlines and error replies; a
    session owns the game, how an observation goes on the wire, what an action is and what a trial
    (round) leaves behind. Subclasses: ``HFOSession``, ``ArenaSession``."""

    kind = "session"  #: "hfo", "arena" or "match": the join reply's ``kind``
    seats: Sequence[SeatInfo] = ()
    teams: tuple[str, ...] = ()  #: what a join request may name as its team
    #: what a join request may name as its ``action_set``, the default first (empty: one set, not named)
    action_sets: tuple[str, ...] = ()
    trials = 0  #: trials (rounds) ``run()`` plays by default
    #: what a seat without an action plays; ``None``: the cycle is not played but sent again
    idle_action: object = None
    idle_name = "nothing"  #: ``idle_action`` in error replies and events
    #: the observation encodings whose seats may join as a bundle (docs/PROTOCOL.md, "Bundles"); empty: none
    bundle_encodings: tuple[str, ...] = ()
    #: how long ``MatchServer.run`` waits for the remote seats before starting without the missing
    #: ones (their fallback, or the idle action, plays them); None: until every remote seat is taken
    join_wait_s: float | None = None

    def warm_up(self) -> None:
        """Load what the game compiles or loads on its first cycles before the match waits on it
        (the server calls this once, after it is up: agents join meanwhile). Nothing by default."""
        return None

    @abstractmethod
    def encoding(self, requested) -> str:
        """The observation encoding granted for a join request's ``observation_encoding`` (raise
        ``BadMessage`` to refuse it); ``encode`` reads it back as ``seat.encoding``."""

    def action_set(self, requested) -> str:
        """The action set granted for a join request's ``action_set`` (absent: the default, the first
        of ``action_sets``); ``BadMessage('wrong_schema')`` for a set this session does not offer.
        ``parse_action`` and ``join_fields`` read it back."""
        if requested is None:
            return self.action_sets[0] if self.action_sets else ""
        if requested not in self.action_sets:
            offered = (
                f"one of {', '.join(map(repr, self.action_sets))}"
                if self.action_sets
                else f"left out (this {self.kind} session has one action set)"
            )
            raise BadMessage("wrong_schema", f"action_set must be {offered}, got {requested!r:.40}")
        return requested

    @abstractmethod
    def join_fields(self, index: int, action_set: str, encoding: str = "") -> dict:
        """The session's part of the join reply for seat ``index`` playing ``action_set``, its
        observations in ``encoding`` (the one ``encoding`` granted): at least ``observation`` (the
        layout) and ``actions``."""

    @abstractmethod
    def begin(self, trial: int) -> tuple[int, list]:
        """Start trial ``trial``: its seed and every seat's first observation."""

    @abstractmethod
    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        """Reset a local (or fallback) policy of seat ``index`` for the trial seeded ``seed``."""

    @abstractmethod
    def act(self, policy: Policy, observation) -> object:
        """A local policy's action, as ``step`` takes it."""

    @abstractmethod
    def parse_action(self, value, seat: SeatChannel) -> object:
        """A network action message's ``action`` field from ``seat`` (in its ``action_set``), as
        ``step`` takes it; ``BadMessage`` if invalid."""

    @abstractmethod
    def step(self, actions: list) -> tuple[list, str, object]:
        """Play one cycle: the observations after it, the status (``PLAYING`` or the outcome's name)
        and the cycle's events (for the sink and the monitor)."""

    @abstractmethod
    def encode(self, seat: SeatChannel, head: str, seed: int, observation) -> tuple[bytes, bytes]:
        """One observation message for ``seat``: its payload and its header (``b""`` when the whole
        message is the payload; arena frames put their JSON header beside the bytes). ``head`` is the
        message's start, ``{"type":"obs","seq":N,"trial":T,"cycle":C,"status":"S","seed":`` (the
        seed is the session's to add). The server signs and publishes it."""

    def encode_bundle(self, seats: Sequence[SeatChannel], head: str, seed: int, observations) -> tuple[list, bytes]:
        """A bundle's observation message (docs/PROTOCOL.md, "Bundles"): each seat's part, in the
        order of ``seats``, and the header they share. Only sessions that take the ``bundle`` join
        field have one."""
        raise NotImplementedError(f"a {self.kind} session has no bundles")

    @abstractmethod
    def record(self, trial: int, seed: int):
        """What the trial that just ended leaves: an object with ``summary() -> dict``."""

    @abstractmethod
    def cycle_record(self, trial: int, cycle: int, status: str, events, actions: list, late: list[int]) -> dict:
        """The sink's and the monitor's record of the cycle just played (arrays as numpy arrays)."""


__all__ = ["SeatChannel", "SeatInfo", "Session"]
