"""The seats of a match and who holds them: ``SeatTable`` answers joins (which free seat, its
token, rejoining with a token), follows the agents' liveliness tokens (connected or gone) and
reports the seats for the status; ``Seat`` is one seat's state. The server (sim/server/server.py)
owns one table and keeps the cycle's own state (actions, deadlines, error replies)."""

from __future__ import annotations

import hmac
import secrets
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from sim.policy import Policy
from sim.server.protocol import JOIN_FIELDS, JOIN_GRACE_S, NAME_CHARS, ROLES, BadMessage, check_protocol
from sim.server.session import SeatInfo, Session


@dataclass
class Seat:
    """One seat: who plays it (a local policy, or a remote agent holding its token) and its counters."""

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

    def holds(self, token) -> bool:
        """``token`` is this seat's (compared in constant time)."""
        return isinstance(token, str) and bool(self.token) and hmac.compare_digest(token, self.token)

    def describe(self) -> str:
        return f"{self.team} {self.unum}{' (goalie)' if self.goalie else ''}"


class SeatTable:
    """Every seat of a match (``all``), the remote ones (``remote``), joins, tokens and presence.
    ``lock`` is shared with the server, whose cycle state depends on who is connected; ``changed``
    is set whenever an agent comes or goes."""

    def __init__(
        self,
        infos: Sequence[SeatInfo],
        policies: Sequence[Policy | None],
        fallback: dict[int, Policy] | None = None,
        *,
        lock: threading.Lock | None = None,
    ):
        self.all = [
            Seat(i, info.team, info.unum, info.goalie, policy)
            for i, (info, policy) in enumerate(zip(infos, policies, strict=True))
        ]
        for index, policy in (fallback or {}).items():
            self.all[index].fallback = policy
        self.remote = [seat for seat in self.all if seat.remote]
        self.lock = lock or threading.Lock()
        self.changed = threading.Event()

    def holder(self, token) -> Seat | None:
        """The remote seat that holds ``token``, if any."""
        return next((seat for seat in self.remote if seat.holds(token)), None)

    def all_connected(self) -> bool:
        return all(seat.connected for seat in self.remote)

    # -- joining ------------------------------------------------------------------------------------
    def join(self, request, session: Session, started: bool) -> tuple[Seat, bool, str]:
        """Grant a join request (docs/PROTOCOL.md, "Joining"): the seat, whether it is a rejoin, and
        the observation encoding granted. ``BadMessage`` names what is wrong with the request or
        why no seat is free. The seat counts as connected once its agent's liveliness token appears
        (``presence``)."""
        check_protocol(request)
        team, role, unum, token = (request.get(key) for key in JOIN_FIELDS)
        name = str(request.get("name", ""))[:NAME_CHARS]
        encoding, binary = session.encoding(request.get("observation_encoding"))
        if team not in (None, *session.teams):
            raise BadMessage(
                "wrong_schema",
                f"team must be {' or '.join(map(repr, session.teams))} in this "
                f"{session.kind} session, got {team!r:.40}",
            )
        if role not in ROLES:
            raise BadMessage("wrong_schema", f"role must be 'player', 'goalie' or 'any', got {role!r:.40}")
        if unum is not None and (isinstance(unum, bool) or not isinstance(unum, int)):
            raise BadMessage("wrong_type", f"unum must be an integer, got {unum!r:.40}")
        with self.lock:
            if token is not None:
                seat = self.holder(token)
                if seat is None:
                    raise BadMessage("bad_token", "no seat holds this token (tokens are valid for one server run)")
                rejoin = True
            else:
                seat = self._free_seat(team, role, unum, started)
                seat.token = secrets.token_hex(16)
                rejoin = False
            # the seat counts as connected once the agent's liveliness token appears: the agent
            # declares it after its subscribers, so observations published from then on reach it
            seat.presence = secrets.token_hex(8)
            seat.taken, seat.rejoin, seat.joined_at = True, rejoin, time.monotonic()
            seat.name = name or seat.name
            seat.binary = binary
        return seat, rejoin, encoding

    def _free_seat(self, team, role, unum, started: bool) -> Seat:
        now = time.monotonic()
        for seat in self.remote:  # a join whose agent never showed up frees its seat again
            if seat.taken and not seat.connected and not started and now - seat.joined_at > JOIN_GRACE_S:
                seat.taken, seat.token = False, ""
        free = [
            seat
            for seat in self.remote
            if not seat.taken
            and (team is None or seat.team == team)
            and (role in (None, "any") or seat.goalie == (role == "goalie"))
        ]
        if not free:
            wanted = " ".join(str(v) for v in (team, role) if v) or "any"
            raise BadMessage(
                "no_seat",
                f"no free remote seat for {wanted}; remote seats: "
                + ", ".join(f"{seat.describe()}{' taken' if seat.taken else ''}" for seat in self.remote),
            )
        return next((seat for seat in free if seat.unum == unum), free[0])

    # -- presence -----------------------------------------------------------------------------------
    def presence(self, key: str, alive: bool, started: bool) -> Seat | None:
        """An agent liveliness token ``key`` (``.../alive/agent/<seat>/<presence>``) appeared
        (``alive``) or went: the seat now connected or disconnected, or None when the token is a
        stranger's, an old connection's that a rejoin replaced, or a seat already gone. Before the
        match a seat whose agent left is free again."""
        parts = key.rsplit("/", 2)
        if len(parts) != 3:
            return None
        try:
            seat = self.all[int(parts[1])]
        except (ValueError, IndexError):
            return None
        if not seat.remote or seat.presence != parts[2]:
            return None
        with self.lock:
            if alive:
                seat.connected = True
                return seat
            if not seat.connected:
                return None
            seat.connected = False
            if not started:
                seat.taken = False
                seat.token = ""
        return seat

    # -- status -------------------------------------------------------------------------------------
    def rows(self) -> list[dict]:
        """The status's ``seats``."""
        return [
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
            for s in self.all
        ]


__all__ = ["Seat", "SeatTable"]
