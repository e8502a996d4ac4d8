"""The action sets an HFO seat may play over the network (docs/PROTOCOL.md, "Action sets"): HFO's
low-level commands, its high-level behaviours and its mid-level ones. A join request names one
(``action_set``, default ``"low"``); the join reply describes it (``actions``, ``parameters``,
``unums``); ``parse`` checks an action message's ``action`` field against it. A high- or mid-level
action is played as the low-level command that the seat's ``sim.highlevel.Controller`` decides for
it each cycle from the seat's own view, as ``sim.hfo_v0`` does in-process (``HFOSession.step``).

Another set is one more ``ActionSet`` in ``ACTION_SETS``: a name, what the reply says of it, and a
``parse`` that returns what ``HFOSession.step`` plays (a low-level ``Action``, or an action that the
seat's controller turns into one).
"""

from __future__ import annotations

import math

from sim.actions import NOOP, Action, ActionType
from sim.highlevel import (
    DEFENSE_TYPES,
    MID_LEVEL_PARAMETERS,
    OFFENSE_TYPES,
    HighLevelAction,
    HighLevelType,
    MidLevelAction,
    MidLevelType,
    as_mid_level,
)
from sim.policy import SeatSpec
from sim.server.protocol import BadMessage

LOW_LEVEL_NAMES = {kind.name: int(kind) for kind in ActionType}
#: the high-level types that take a uniform number: the teammate to pass to, the opponent to mark
TARGETED = (HighLevelType.PASS, HighLevelType.MARK_PLAYER)


def _number(value, what: str) -> float:
    """A JSON number (not a boolean), finite; ``wrong_type`` / ``not_finite`` if not."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadMessage("wrong_type", f"{what} must be a number, got {value!r:.40}")
    if not math.isfinite(value):
        raise BadMessage("not_finite", f"{what} must be finite, got {value}")
    return float(value)


def _type(value, names: dict[str, int], what: str) -> int:
    """An action type given by name (any case) or number, one of ``names``' values."""
    listed = ", ".join(f"{name} {number}" for name, number in names.items())
    if isinstance(value, str):
        if value.upper() not in names:
            raise BadMessage("unknown_action", f"unknown {what} type {value!r:.40}; this seat's: {listed}")
        return names[value.upper()]
    if isinstance(value, bool) or not isinstance(value, int):
        raise BadMessage("wrong_type", f"{what} type must be an integer or a name, got {value!r:.40}")
    if value not in names.values():
        raise BadMessage("unknown_action", f"unknown {what} type {value}; this seat's: {listed}")
    return value


def _as_list(value, form: str) -> list:
    if isinstance(value, (int, str)) and not isinstance(value, bool):
        return [value]
    if not isinstance(value, list) or not value:
        raise BadMessage("wrong_type", f"'action' must be {form}, got {value!r:.60}")
    return value


def _other_team_type(value, types: dict[str, int]) -> HighLevelType | None:
    """The high-level type ``value`` names when it is one of the other team's (else None)."""
    names = {kind.name: kind for kind in HighLevelType}
    if isinstance(value, str):
        kind = names.get(value.upper())
    elif isinstance(value, int) and not isinstance(value, bool) and value in set(map(int, HighLevelType)):
        kind = HighLevelType(value)
    else:
        return None
    return kind if kind is not None and kind.name not in types else None


class ActionSet:
    """One action set: its ``name`` (the join's ``action_set``), the reply's description of it for
    a seat, and ``parse``."""

    name = ""

    def describe(self, spec: SeatSpec) -> dict:
        """The join reply's fields for a seat playing this set: at least ``actions`` (name -> number)."""
        raise NotImplementedError

    def parse(self, value, spec: SeatSpec):
        """The ``action`` field of an action message, as ``HFOSession.step`` takes it."""
        raise NotImplementedError


class LowLevel(ActionSet):
    """HFO's low-level commands: ``[type, power, direction]``, type 0..5 or its name."""

    name = "low"

    def describe(self, spec: SeatSpec) -> dict:
        return {"actions": LOW_LEVEL_NAMES}

    def parse(self, value, spec: SeatSpec) -> Action:
        return Action(*parse_low_level(value))  # an Action takes sanitize's fast path


def parse_low_level(value) -> list:
    """The ``action`` field in the low-level set: ``[type, power, direction]`` (power and direction
    optional), type an integer 0..5 or its name. Returns ``[type, power, direction]`` with the
    numbers as sent."""
    if isinstance(value, (int, str)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not 1 <= len(value) <= 3:
        raise BadMessage("wrong_type", f"'action' must be a list [type, power, direction], got {value!r:.60}")
    kind = value[0]
    if isinstance(kind, str):
        if kind.upper() not in LOW_LEVEL_NAMES:
            raise BadMessage("unknown_action", f"unknown action type {kind!r:.40}; known: {', '.join(LOW_LEVEL_NAMES)}")
        kind = LOW_LEVEL_NAMES[kind.upper()]
    elif isinstance(kind, bool) or not isinstance(kind, int):
        raise BadMessage("wrong_type", f"action type must be an integer 0..5 or a name, got {kind!r:.40}")
    elif not 0 <= kind < len(LOW_LEVEL_NAMES):
        raise BadMessage("unknown_action", f"unknown action type {kind} (0..5: {' '.join(LOW_LEVEL_NAMES)})")
    numbers = [0.0, 0.0]
    for position, name in ((1, "power"), (2, "direction")):
        if len(value) > position:
            numbers[position - 1] = _number(value[position], name)
    return [kind, numbers[0], numbers[1]]


class HighLevel(ActionSet):
    """HFO's high-level behaviours (``sim.highlevel``): ``[type]`` or ``[type, unum]`` (PASS to a
    teammate, MARK_PLAYER an opponent, by Touchline uniform number), type HFO's number or name; the
    offense's MOVE, SHOOT, PASS, DRIBBLE, NOOP, the defense's MOVE, REDUCE_ANGLE_TO_GOAL,
    MARK_PLAYER, DEFEND_GOAL, GO_TO_BALL, REORIENT, CATCH, NOOP."""

    name = "high"

    @staticmethod
    def _types(spec: SeatSpec) -> dict[str, int]:
        return {kind.name: int(kind) for kind in (OFFENSE_TYPES if spec.team == "offense" else DEFENSE_TYPES)}

    @staticmethod
    def _targets(spec: SeatSpec) -> dict[int, list[int]]:
        if spec.team == "offense":
            return {HighLevelType.PASS: [unum for unum in range(1, spec.teammates + 2) if unum != spec.unum]}
        return {HighLevelType.MARK_PLAYER: list(range(1, spec.opponents + 1))}

    def describe(self, spec: SeatSpec) -> dict:
        targets = self._targets(spec)
        return {
            "actions": self._types(spec),
            "parameters": {name: ["unum"] if number in targets else [] for name, number in self._types(spec).items()},
            "unums": {HighLevelType(number).name: unums for number, unums in targets.items()},
        }

    def parse(self, value, spec: SeatSpec) -> HighLevelAction:
        value = _as_list(value, "a high-level action [type] or [type, unum]")
        types = self._types(spec)
        other = _other_team_type(value[0], types)
        if other is not None:
            listed = ", ".join(f"{name} {number}" for name, number in types.items())
            raise BadMessage(
                "unknown_action", f"{other.name} ({int(other)}) is not an {spec.team} action; this seat's: {listed}"
            )
        kind = HighLevelType(_type(value[0], types, f"{spec.team} high-level action"))
        targets = self._targets(spec).get(kind)
        if targets is None:
            if len(value) > 1:
                raise BadMessage("wrong_schema", f"{kind.name} takes no argument, got {value!r:.60}")
            return HighLevelAction(kind)
        if len(value) != 2:
            raise BadMessage(
                "wrong_schema", f"{kind.name} takes one argument, a uniform number of {targets}, got {value!r:.60}"
            )
        unum = value[1]
        if isinstance(unum, bool) or not isinstance(unum, int):
            raise BadMessage("wrong_type", f"{kind.name}'s uniform number must be an integer, got {unum!r:.40}")
        if unum not in targets:
            whom = "teammate" if kind == HighLevelType.PASS else "opponent"
            raise BadMessage("unknown_action", f"{kind.name}({unum}) names no {whom}: uniform numbers {targets}")
        return HighLevelAction(kind, unum)


class MidLevel(ActionSet):
    """HFO's mid-level behaviours (``sim.highlevel``): ``[type, x, y, speed]`` with the parameters
    the type takes (KICK_TO x, y, speed; MOVE_TO and DRIBBLE_TO x, y; INTERCEPT none), ``x`` and
    ``y`` HFO's normalised target in [-1, 1], ``speed`` in [0, 3] (clipped, as HFO clips them)."""

    name = "mid"
    #: NOOP as in the high-level set: no body command (what a seat whose policy failed sends)
    types = {**{kind.name: int(kind) for kind in MidLevelType}, "NOOP": int(HighLevelType.NOOP)}

    def describe(self, spec: SeatSpec) -> dict:
        return {
            "actions": self.types,
            "parameters": {
                **{kind.name: list(MID_LEVEL_PARAMETERS[kind]) for kind in MidLevelType},
                "NOOP": [],
            },
        }

    def parse(self, value, spec: SeatSpec) -> MidLevelAction | Action:
        value = _as_list(value, "a mid-level action [type, x, y, speed]")
        number = _type(value[0], self.types, "mid-level action")
        if number == HighLevelType.NOOP:
            if len(value) > 1:
                raise BadMessage("wrong_schema", f"NOOP takes no parameters, got {value!r:.60}")
            return NOOP
        kind = MidLevelType(number)
        needed = MID_LEVEL_PARAMETERS[kind]
        if len(value) - 1 != len(needed):
            raise BadMessage(
                "wrong_schema",
                f"{kind.name} takes ({', '.join(needed) or 'no parameters'}), got {value!r:.60}",
            )
        numbers = [_number(number, name) for number, name in zip(value[1:], needed, strict=True)]
        return as_mid_level([int(kind), *numbers])


ACTION_SETS = {action_set.name: action_set for action_set in (LowLevel(), HighLevel(), MidLevel())}

__all__ = ["ACTION_SETS", "LOW_LEVEL_NAMES", "ActionSet", "HighLevel", "LowLevel", "MidLevel", "parse_low_level"]
