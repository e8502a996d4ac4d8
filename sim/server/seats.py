"""The seats of a match and who holds them: ``SeatTable`` answers joins (reservations, seat keys,
rejoins with a proof of the key), follows the agents' liveliness tokens (a reservation confirmed,
an agent gone) and reports the seats for the status; ``Seat`` is one seat's state, ``Reservation``
one join awaiting its agent's liveliness token. The server (sim/server/server.py) owns one table and
keeps the cycle's own state (actions, deadlines, error replies).

A join does not take a seat: it reserves it. Several reservations may wait on one seat; the first
whose liveliness token appears holds the seat, the others are void, and a reservation expires
``JOIN_GRACE_S`` after its join. So joins that are never followed by a token (a crashed agent, or
someone squatting the seats) hold nothing."""

from __future__ import annotations

import hmac
import secrets
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Sequence
from dataclasses import dataclass, field

from sim.policy import Policy
from sim.server.protocol import (
    JOIN_GRACE_S,
    KEY_BYTES,
    MAX_PENDING_JOINS,
    NAME_CHARS,
    ROLES,
    BadMessage,
    check_join,
    rejoin_proof,
)
from sim.server.session import SeatInfo, Session

REPLAY_MEMORY = 256  #: accepted actions per seat whose MACs are remembered: a replay of one is dropped unread


@dataclass
class Seat:
    """One seat: who plays it (a local policy, or a remote agent holding its key) and its counters."""

    index: int
    team: str
    unum: int
    goalie: bool
    policy: Policy | None  #: local seats
    fallback: Policy | None = None
    key: bytes = b""  #: the holder's key (empty: nobody holds the seat)
    presence: str = ""  #: the holder's liveliness token name
    name: str = ""
    taken: bool = False  #: a holder: connected, or away after the start and kept for its key
    rejoin: bool = False
    connected: bool = False
    acted: bool = False  #: the holder's agent has had an action accepted
    errors: dict = field(default_factory=dict)
    late: int = 0
    seq: int = 0  #: messages sent on the seat's observation key
    messages_this_cycle: int = 0
    flood_reported: bool = False
    publisher_obs: object = None
    publisher_error: object = None
    encoding: str = ""  #: how the session encodes this seat's observations (granted at the join)
    action_set: str = ""  #: the action set the holder plays in (granted at the join; "" where there is one)
    bundle: str = ""  #: the holder's bundle id ("": its observations and actions go on the seat's own keys)
    accepted: deque = field(default_factory=lambda: deque(maxlen=REPLAY_MEMORY))
    accepted_set: set = field(default_factory=set)
    seen_this_cycle: set = field(default_factory=set)  #: MACs of the signed messages of this cycle

    @property
    def remote(self) -> bool:
        return self.policy is None

    def remember(self, mac: bytes) -> None:
        """An accepted action's MAC: the same message again is a replay."""
        if len(self.accepted) == self.accepted.maxlen:
            self.accepted_set.discard(self.accepted[0])
        self.accepted.append(mac)
        self.accepted_set.add(mac)

    def describe(self) -> str:
        return f"{self.team} {self.unum}{' (goalie)' if self.goalie else ''}"


@dataclass
class Reservation:
    """A granted join awaiting its agent's liveliness token."""

    join_id: str
    request: dict
    seat: Seat
    key: bytes
    presence: str
    encoding: str
    action_set: str
    name: str
    rejoin: bool
    made: float
    bundle: str = ""
    reply: str | None = None  #: the join reply, as sent: the same request gets it again


class SeatTable:
    """Every seat of a match (``all``), the remote ones (``remote``), joins, keys and presence.
    ``lock`` is shared with the server, whose cycle state depends on who is connected; ``changed``
    is set whenever an agent comes or goes."""

    def __init__(
        self,
        infos: Sequence[SeatInfo],
        policies: Sequence[Policy | None],
        fallback: dict[int, Policy] | None = None,
        *,
        lock: threading.Lock | None = None,
        grace_s: float = JOIN_GRACE_S,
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
        self.grace_s = grace_s
        self.pending: OrderedDict[str, Reservation] = OrderedDict()  #: by join id, oldest first
        self.spent: OrderedDict[str, None] = OrderedDict()  #: join ids whose agent connected

    def all_connected(self) -> bool:
        return all(seat.connected for seat in self.remote)

    # -- joining ------------------------------------------------------------------------------------
    def join(self, request, session: Session) -> Reservation:
        """Grant a join request (docs/PROTOCOL.md, "Joining"): a reservation, the same one for the
        same join id (its ``reply`` set once by the server). ``BadMessage`` names what is wrong with
        the request or why no seat is free. The seat is the agent's once its liveliness token
        appears (``presence``)."""
        request = check_join(request)
        join_id = request["join_id"]
        with self.lock:
            self._expire(time.monotonic())
            known = self.pending.get(join_id)
            if known is not None:
                if known.request != request:
                    raise BadMessage("join_id_reused", f"join id {join_id} came with another request: choose a new one")
                return known
            if join_id in self.spent:
                raise BadMessage(
                    "join_id_reused", f"join id {join_id} was used by an agent that connected: choose a new one"
                )
        team, role, unum = request["team"], request["role"], request["unum"]
        encoding = session.encoding(request["observation_encoding"])
        action_set = session.action_set(request["action_set"])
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
        name = str(request["name"] or "")[:NAME_CHARS]
        bundle = request["bundle"] or ""
        if bundle and encoding not in session.bundle_encodings:
            offered = " or ".join(map(repr, session.bundle_encodings)) or "nothing: this session has no bundles"
            raise BadMessage(
                "wrong_schema",
                f"bundle needs observation_encoding {offered} in this {session.kind} session "
                f"(the join's encoding: {encoding!r})",
            )
        with self.lock:
            if request["seat"] is not None:
                seat = self._rejoined(request["seat"], join_id, request["proof"])
                key, rejoin = seat.key, True
            else:
                seat = self._free_seat(team, role, unum)
                key, rejoin = secrets.token_bytes(KEY_BYTES), False
            while len(self.pending) >= MAX_PENDING_JOINS:
                self.pending.popitem(last=False)
            reservation = Reservation(
                join_id,
                request,
                seat,
                key,
                secrets.token_hex(8),
                encoding,
                action_set,
                name,
                rejoin,
                time.monotonic(),
                bundle,
            )
            self.pending[join_id] = reservation
        return reservation

    def _expire(self, now: float) -> None:
        while self.pending:
            oldest = next(iter(self.pending.values()))
            if now - oldest.made <= self.grace_s:
                break
            self.pending.popitem(last=False)

    def _rejoined(self, index: int, join_id: str, proof: str) -> Seat:
        if not 0 <= index < len(self.all) or not self.all[index].remote:
            raise BadMessage("bad_proof", f"seat {index} is not a remote seat of this match")
        seat = self.all[index]
        if not seat.taken or not hmac.compare_digest(proof.encode(), rejoin_proof(seat.key, join_id).encode()):
            raise BadMessage(
                "bad_proof",
                f"seat {index} has no holder with this key (keys last one server run; a seat whose agent "
                "left before the start, or before its first action, is free again): join without seat and proof",
            )
        return seat

    def _free_seat(self, team, role, unum) -> Seat:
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
        waiting = {seat.index: 0 for seat in free}
        for reservation in self.pending.values():
            if reservation.seat.index in waiting:
                waiting[reservation.seat.index] += 1
        # the asked-for number first, then the seat fewest joins wait on: agents joining at once get
        # different seats, and reservations never followed by a token only share a seat
        return min(free, key=lambda seat: (unum is not None and seat.unum != unum, waiting[seat.index], seat.index))

    # -- presence -----------------------------------------------------------------------------------
    def presence(self, key: str, alive: bool, started: bool) -> tuple[str, Seat, object] | None:
        """An agent liveliness token ``key`` (``.../alive/agent/<seat>/<presence>``) appeared
        (``alive``) or went. Returns None when the token is nobody's (a stranger's, an old
        connection's that a rejoin replaced), else ``(what, seat, detail)``:

        - ``("connected", seat, evicted)``: a reservation now holds the seat; ``evicted`` is the
          presence of the connection a rejoin replaced (or None);
        - ``("void", seat, reservation)``: the token of an expired or outrun reservation;
        - ``("left", seat, None)``: the holder went. Before the match, or when its agent never had
          an action accepted, the seat is free again; else it is kept for its key."""
        parts = key.rsplit("/", 2)
        if len(parts) != 3:
            return None
        try:
            index = int(parts[1])
            seat = self.all[index]
        except (ValueError, IndexError):
            return None
        presence = parts[2]
        with self.lock:
            if alive:
                reservation = next(
                    (r for r in self.pending.values() if r.seat is seat and r.presence == presence), None
                )
                if reservation is None:
                    return None
                del self.pending[reservation.join_id]
                if time.monotonic() - reservation.made > self.grace_s or (
                    seat.taken and not (reservation.rejoin and reservation.key == seat.key)
                ):
                    return "void", seat, reservation
                self.spent[reservation.join_id] = None
                while len(self.spent) > 4 * MAX_PENDING_JOINS:
                    self.spent.popitem(last=False)
                evicted = seat.presence if seat.connected and seat.presence != presence else None
                seat.key, seat.presence, seat.name = reservation.key, presence, reservation.name or seat.name
                seat.taken = seat.connected = True
                seat.rejoin, seat.encoding = reservation.rejoin, reservation.encoding
                seat.action_set, seat.bundle = reservation.action_set, reservation.bundle
                seat.acted = seat.acted and reservation.rejoin  # a fresh holder has not acted yet
                return "connected", seat, evicted
            if not seat.remote or not seat.connected or seat.presence != presence:
                return None
            seat.connected = False
            if not started or not seat.acted:
                seat.taken, seat.key, seat.presence = False, b"", ""
        return "left", seat, None

    # -- status -------------------------------------------------------------------------------------
    def rows(self) -> list[dict]:
        """The status's ``seats``."""
        with self.lock:
            self._expire(time.monotonic())
            waiting = [sum(r.seat is seat for r in self.pending.values()) for seat in self.all]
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
                "waiting_joins": waiting[s.index],
                "late": s.late,
                "errors": dict(s.errors),
            }
            for s in self.all
        ]


__all__ = ["Reservation", "Seat", "SeatTable"]
