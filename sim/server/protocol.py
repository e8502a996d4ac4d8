"""The wire protocol of the match server (docs/PROTOCOL.md): its version, keys, message fields and
limits, the messages the server formats, how messages are signed, and ``BadMessage`` with its
machine-readable error codes. Nothing here holds state; the server (sim/server/server.py) and the
sessions use it, and so does the Python client (agents/client/)."""

from __future__ import annotations

import hmac
import json
import os
import re
from collections.abc import Sequence

import zenoh

PROTOCOL_VERSION = 2
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7450"
KEY_ROOT = "touchline"
#: a join whose agent's liveliness token has not appeared by then is void (its reservation expires)
JOIN_GRACE_S = 3.0
MAX_PENDING_JOINS = 64  #: reservations awaiting their liveliness token, all seats together (oldest void first)
PLAYING = "IN_GAME"  #: the status of every cycle but a trial's (or round's) last, in every kind of session

#: a join request's fields: ``protocol`` and ``join_id`` are required, the others optional
JOIN_FIELDS = (
    "protocol",
    "join_id",
    "team",
    "role",
    "unum",
    "seat",
    "proof",
    "name",
    "observation_encoding",
    "action_set",
    "bundle",
)
ROLES = (None, "player", "goalie", "any")
NAME_CHARS = 64  #: characters of a join request's ``name`` the server keeps
JOIN_ID = re.compile(r"[A-Za-z0-9_-]{8,64}")
#: a bundle id (join field ``bundle``): the seats of one team joined with the same id get one
#: observation message and send one action message per cycle (docs/PROTOCOL.md, "Bundles")
BUNDLE_ID = re.compile(r"[A-Za-z0-9_-]{16,64}")
#: an action message has exactly these fields
ACTION_FIELDS = {"trial", "cycle", "action"}

#: the per-cycle publishers (observations, actions, bundles) send zenoh's "express" messages (each
#: at once, never batched) only with ``TOUCHLINE_ZENOH_EXPRESS=1`` in the environment: without, a 1v1
#: match was faster on this project's 2-core machine (bench/net_speed.py's ``net_1v1_express``;
#: docs/PROTOCOL.md, "Speed", item 5)
EXPRESS = os.environ.get("TOUCHLINE_ZENOH_EXPRESS", "") == "1"
PER_CYCLE = {"express": EXPRESS, "congestion_control": zenoh.CongestionControl.BLOCK}


# -- signing ----------------------------------------------------------------------------------------
KEY_BYTES = 32  #: a seat key: 32 random bytes, given once, in the join reply (64 hex digits)
MAC_BYTES = 32  #: HMAC-SHA256: the first bytes of every signed message's attachment
ACT, OBS, ERR, REJOIN = b"act", b"obs", b"err", b"rejoin"  #: what a MAC is for: the first bytes it covers
BUNDLE_OBS, BUNDLE_ACT = b"bobs", b"bact"  #: a bundle's observation and action messages (one MAC per seat)
MAX_BUNDLE = 11  #: seats in one bundle at most (a team)


def sign(key: bytes, label: bytes, payload: bytes, header: bytes = b"") -> bytes:
    """The MAC of a message: HMAC-SHA256 with the seat key over ``label + header + payload``
    (``header``: an arena frame's JSON header, which rides in the attachment after the MAC)."""
    return hmac.digest(key, label + header + payload, "sha256")  # by name: the one-shot OpenSSL path


def verify(key: bytes, label: bytes, payload: bytes, attachment: bytes | None) -> bytes | None:
    """The header of a message whose attachment starts with the right MAC (``b""`` when there is
    none), or None for a message that is not signed with ``key`` (compared in constant time)."""
    if not key or attachment is None or len(attachment) < MAC_BYTES:
        return None
    header = attachment[MAC_BYTES:]
    if not hmac.compare_digest(attachment[:MAC_BYTES], sign(key, label, payload, header)):
        return None
    return header


def undeclare_all(entities) -> None:
    """Undeclare zenoh entities (publishers, subscribers, tokens, queryables), the last declared
    first; one already gone with its session or publisher is skipped."""
    for entity in reversed(list(entities)):
        try:
            entity.undeclare()
        except Exception:
            pass


def direct(callback):
    """``callback`` as a zenoh handler run in the thread that received the sample: zenoh-python runs a
    plain Python callback in a Python thread of its own, fed by the receiving thread, which costs a
    thread hand-off (a wake-up and a context switch) per message. For the per-cycle messages
    only, whose callbacks are short and never wait on zenoh themselves."""
    return zenoh.handlers.Callback(callback, indirect=False)


def rejoin_proof(key: bytes, join_id: str) -> str:
    """What a rejoin sends instead of its key: HMAC-SHA256(key, "rejoin" + join_id), in hex."""
    return sign(key, REJOIN, join_id.encode()).hex()


class Keys:
    """The key expressions of one match (docs/PROTOCOL.md, "Keys")."""

    def __init__(self, server: str, match: str):
        self.base = f"{KEY_ROOT}/{server}/{match}"
        self.join = f"{self.base}/join"
        self.status = f"{self.base}/status"
        self.events = f"{self.base}/events"
        self.monitor = f"{self.base}/monitor"
        self.server_alive = f"{self.base}/alive/server"
        self.agents_alive = f"{self.base}/alive/agent"

    def seat(self, index: int) -> str:
        return f"{self.base}/seat/{index}"

    def observation(self, index: int) -> str:
        return f"{self.seat(index)}/obs"

    def action(self, index: int) -> str:
        return f"{self.seat(index)}/act"

    def error(self, index: int) -> str:
        return f"{self.seat(index)}/error"

    def bundle(self, team: str, bundle: str) -> tuple[str, str]:
        """A bundle's observation and action keys (under the team, so that an ACL rule per team covers them)."""
        base = f"{self.base}/team/{team}/bundle/{bundle}"
        return f"{base}/obs", f"{base}/act"

    def agent_alive(self, index: int, presence: str) -> str:
        return f"{self.agents_alive}/{index}/{presence}"

    def seat_keys(self, index: int) -> dict:
        """The join reply's ``keys``: where seat ``index`` reads, writes and watches."""
        return {
            "observation": self.observation(index),
            "action": self.action(index),
            "error": self.error(index),
            "events": self.events,
            "monitor": self.monitor,
            "server_alive": self.server_alive,
        }


# -- input checking ---------------------------------------------------------------------------------
class BadMessage(Exception):
    """A message the server refuses; ``code`` is the machine-readable error name (docs/PROTOCOL.md,
    "Errors")."""

    def __init__(self, code: str, detail: str):
        super().__init__(detail)
        self.code = code
        self.detail = detail


def _reject_constant(name: str):
    raise BadMessage("not_finite", f"{name} is not a number JSON allows (NaN and infinities are refused)")


def decode_json(payload: bytes) -> object:
    """Parse a message: bytes that are not UTF-8 JSON raise ``BadMessage('not_json')``."""
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as error:
        raise BadMessage("not_json", f"message is not UTF-8 text: {error}") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except BadMessage:
        raise
    except (ValueError, RecursionError) as error:
        raise BadMessage("not_json", f"message is not JSON: {error}") from None


def integer_field(message: dict, name: str) -> int:
    """``message[name]``, which must be a JSON integer (not a boolean); ``BadMessage('wrong_type')`` if not."""
    value = message[name]
    if isinstance(value, bool) or not isinstance(value, int):
        raise BadMessage("wrong_type", f"'{name}' must be an integer, got {type(value).__name__} {value!r:.40}")
    return value


def check_join(request) -> dict:
    """A join request, checked in this order (docs/PROTOCOL.md, "Joining"): a JSON object, this
    protocol version, no unknown fields, a well-formed ``join_id``, a rejoin's ``seat`` and
    ``proof`` together. Returns the request with every optional field present (None when absent)."""
    if not isinstance(request, dict):
        raise BadMessage("wrong_schema", "a join request is a JSON object")
    version = request.get("protocol")
    if version != PROTOCOL_VERSION:
        older = (
            " (protocol 1 sent seat tokens in clear; protocol 2 signs every message with a per-seat key: "
            "update the client, docs/PROTOCOL.md)"
            if version == 1
            else ""
        )
        raise BadMessage(
            "protocol_version",
            f"this server speaks protocol {PROTOCOL_VERSION}, the join asked for {version!r:.20}{older}",
        )
    unknown = sorted(set(request) - set(JOIN_FIELDS))
    if unknown:
        raise BadMessage("wrong_schema", f"unknown join field(s) {unknown!r:.80}; known: {', '.join(JOIN_FIELDS)}")
    join_id = request.get("join_id")
    if not isinstance(join_id, str) or not JOIN_ID.fullmatch(join_id):
        raise BadMessage(
            "wrong_schema",
            f"join_id must be 8-64 letters, digits, '-' or '_', chosen afresh for every join, got {join_id!r:.40}",
        )
    if (request.get("seat") is None) != (request.get("proof") is None):
        raise BadMessage("wrong_schema", "a rejoin gives both 'seat' and 'proof'; a first join gives neither")
    seat, proof = request.get("seat"), request.get("proof")
    if seat is not None and (isinstance(seat, bool) or not isinstance(seat, int)):
        raise BadMessage("wrong_type", f"seat must be an integer, got {seat!r:.40}")
    if proof is not None and not isinstance(proof, str):
        raise BadMessage("wrong_type", f"proof must be a hex string, got {proof!r:.40}")
    bundle = request.get("bundle")
    if bundle is not None and (not isinstance(bundle, str) or not BUNDLE_ID.fullmatch(bundle)):
        raise BadMessage(
            "wrong_schema", f"bundle must be 16-64 letters, digits, '-' or '_' (or absent), got {bundle!r:.40}"
        )
    return {name: request.get(name) for name in JOIN_FIELDS}


def bundle_attachment(macs: Sequence[bytes], header: bytes) -> bytes:
    """A bundle message's attachment: the number of MACs (one byte), the MACs (one per seat, in the
    order of the header's seats) and the header (JSON)."""
    return bytes((len(macs),)) + b"".join(macs) + header


def split_bundle_attachment(attachment: bytes) -> tuple[list[bytes], bytes] | None:
    """``(macs, header)`` of a bundle message's attachment, or None when it cannot be one."""
    if not attachment:
        return None
    count = attachment[0]
    end = 1 + count * MAC_BYTES
    if not 1 <= count <= MAX_BUNDLE or len(attachment) <= end:
        return None
    return [attachment[1 + k * MAC_BYTES : 1 + (k + 1) * MAC_BYTES] for k in range(count)], attachment[end:]


# -- what the server sends --------------------------------------------------------------------------
def whole_ms(value: float) -> float | int:
    """A duration as the join reply gives it: an integer when it is one."""
    return int(value) if float(value).is_integer() else value


def observation_head(seq: int, trial: int, cycle: int, status: str) -> str:
    """The start of an observation message (or an arena frame's header), up to ``"seed":``: the
    session adds the seed and the observation. Formatted by hand: this is the per-cycle hot path."""
    return f'{{"type":"obs","seq":{seq},"trial":{trial},"cycle":{cycle},"status":"{status}","seed":'


def error_reply(code: str, detail: str, seat: int, trial: int, cycle: int, count: int) -> bytes:
    """An error reply on a seat's error key."""
    message = {"error": code, "detail": detail, "seat": seat, "trial": trial, "cycle": cycle, "count": count}
    return json.dumps(message).encode()


def join_error(code: str, detail: str) -> str:
    """A refused join: the query's error reply."""
    return json.dumps({"error": code, "detail": detail})


def end_message(seq: int, reason: str, trials: int, presence: str | None = None) -> bytes:
    """The last message on a seat's observation key; with ``presence``, for that connection only."""
    message = {"type": "end", "seq": seq, "reason": reason, "trials": trials}
    if presence is not None:
        message["presence"] = presence
    return json.dumps(message).encode()


__all__ = [
    "ACT",
    "ACTION_FIELDS",
    "BUNDLE_ACT",
    "BUNDLE_ID",
    "BUNDLE_OBS",
    "DEFAULT_ENDPOINT",
    "EXPRESS",
    "ERR",
    "JOIN_GRACE_S",
    "KEY_BYTES",
    "KEY_ROOT",
    "MAC_BYTES",
    "MAX_BUNDLE",
    "MAX_PENDING_JOINS",
    "OBS",
    "PER_CYCLE",
    "PLAYING",
    "PROTOCOL_VERSION",
    "ROLES",
    "BadMessage",
    "Keys",
    "bundle_attachment",
    "check_join",
    "decode_json",
    "direct",
    "end_message",
    "error_reply",
    "integer_field",
    "join_error",
    "observation_head",
    "rejoin_proof",
    "sign",
    "split_bundle_attachment",
    "undeclare_all",
    "verify",
    "whole_ms",
]
