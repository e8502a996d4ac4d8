"""The wire protocol of the match server (docs/PROTOCOL.md): its version, keys, message fields and
limits, the messages the server formats, and ``BadMessage`` with its machine-readable error codes.
Nothing here holds state; the server (sim/server/server.py) and the sessions use it, and so does the
Python client (agents/client/)."""

from __future__ import annotations

import json

PROTOCOL_VERSION = 1
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7450"
KEY_ROOT = "touchline"
JOIN_GRACE_S = 10.0  #: a joined agent whose liveliness token has not appeared by then loses the seat
PLAYING = "IN_GAME"  #: the status of every cycle but a trial's (or round's) last, in every kind of session

#: a join request's fields (besides ``protocol``) and what ``role`` may be
JOIN_FIELDS = ("team", "role", "unum", "token")
ROLES = (None, "player", "goalie", "any")
NAME_CHARS = 64  #: characters of a join request's ``name`` the server keeps
#: an action message has exactly these fields
ACTION_FIELDS = {"trial", "cycle", "token", "action"}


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


def check_protocol(request) -> None:
    """A join request is a JSON object that asks for this protocol version."""
    if not isinstance(request, dict):
        raise BadMessage("wrong_schema", "a join request is a JSON object")
    version = request.get("protocol")
    if version != PROTOCOL_VERSION:
        raise BadMessage(
            "protocol_version", f"this server speaks protocol {PROTOCOL_VERSION}, the join asked for {version!r}"
        )


# -- what the server sends --------------------------------------------------------------------------
def observation_head(trial: int, cycle: int, status: str) -> str:
    """The start of an observation message (or an arena frame's header), up to ``"seed":``: the
    session adds the seed and the observation. Formatted by hand: this is the per-cycle hot path."""
    return f'{{"type":"obs","trial":{trial},"cycle":{cycle},"status":"{status}","seed":'


def error_reply(code: str, detail: str, seat: int, trial: int, cycle: int, count: int) -> str:
    """An error reply on a seat's error key."""
    return json.dumps({"error": code, "detail": detail, "seat": seat, "trial": trial, "cycle": cycle, "count": count})


def join_error(code: str, detail: str) -> str:
    """A refused join: the query's error reply."""
    return json.dumps({"error": code, "detail": detail})


def end_message(reason: str, trials: int) -> str:
    """The last message on every seat's observation key."""
    return json.dumps({"type": "end", "reason": reason, "trials": trials})


__all__ = [
    "ACTION_FIELDS",
    "DEFAULT_ENDPOINT",
    "JOIN_GRACE_S",
    "KEY_ROOT",
    "PLAYING",
    "PROTOCOL_VERSION",
    "ROLES",
    "BadMessage",
    "Keys",
    "check_protocol",
    "decode_json",
    "end_message",
    "error_reply",
    "integer_field",
    "join_error",
    "observation_head",
]
