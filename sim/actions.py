"""Low-level player commands: the one action encoding every seat, policy and client uses.

An action is ``(type, power, direction)`` with HFO's meaning. ``power`` is used by DASH and KICK;
``direction`` is the angle in degrees relative to the body for DASH, KICK, TACKLE and CATCH (HFO aims
a catch by itself), and the angle to turn by for TURN. ``server_commands`` turns actions into the
server commands HFO's API sends, which ``sim.world.World.step`` executes (there TURN's direction is
the server's moment).
Type numbers are compact (0..5) so that they index a ``Discrete(6)`` space and classifier heads;
``HFO_ACTION_IDS`` maps them to the numbers of HFO's C++/Python API for people porting agents.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np


class ActionType(IntEnum):
    DASH = 0
    TURN = 1
    TACKLE = 2
    KICK = 3
    CATCH = 4
    NOOP = 5


NUM_ACTION_TYPES = len(ActionType)

#: Our action type -> the integer HFO's API uses for the same command (hfo.DASH == 0, ...).
HFO_ACTION_IDS = {
    ActionType.DASH: 0,
    ActionType.TURN: 1,
    ActionType.TACKLE: 2,
    ActionType.KICK: 3,
    ActionType.CATCH: 12,
    ActionType.NOOP: 13,
}
FROM_HFO_ACTION_IDS = {v: k for k, v in HFO_ACTION_IDS.items()}

POWER_RANGE = (-100.0, 100.0)
ANGLE_RANGE = (-180.0, 180.0)


class Action(NamedTuple):
    """One body command. Build with the helpers below (``Dash(100, 0)``) or directly."""

    type: int
    power: float = 0.0
    direction: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.type, self.power, self.direction], dtype=np.float64)


def Dash(power: float, direction: float = 0.0) -> Action:  # noqa: N802 - command names, as in rcssserver
    return Action(ActionType.DASH, power, direction)


def Turn(angle: float) -> Action:  # noqa: N802
    return Action(ActionType.TURN, 0.0, angle)


def Kick(power: float, direction: float) -> Action:  # noqa: N802
    return Action(ActionType.KICK, power, direction)


def Tackle(direction: float) -> Action:  # noqa: N802
    return Action(ActionType.TACKLE, 0.0, direction)


def Catch(direction: float = 0.0) -> Action:  # noqa: N802
    return Action(ActionType.CATCH, 0.0, direction)


NOOP = Action(ActionType.NOOP)


class InvalidAction(ValueError):
    """An action that cannot be interpreted at all (unknown type, not numbers)."""


def _finite(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise InvalidAction(f"{name} must be a number, got {value!r}") from error
    if not math.isfinite(number):
        raise InvalidAction(f"{name} must be finite, got {number}")
    return number


def sanitize(action) -> tuple[Action, str | None]:
    """Turn anything a policy returned into a legal Action.

    Returns the action to execute and a reason when the input had to be changed: an action that
    cannot be read becomes NOOP, out-of-range parameters are clipped (as rcssserver clips them).
    Never raises.
    """
    if type(action) is Action:  # the common case, checked without conversions
        kind, power, direction = action
        if (
            (type(kind) is ActionType or type(kind) is int)
            and 0 <= kind < NUM_ACTION_TYPES
            and -100.0 <= power <= 100.0
            and -180.0 <= direction <= 180.0
        ):  # False for NaN
            return action, None
    if isinstance(action, InvalidAction):  # an action already refused, with the reason (a seat's controller)
        return NOOP, str(action)
    if isinstance(action, Exception):  # what a policy raised instead of answering
        return NOOP, f"the policy raised {type(action).__name__}: {action}"
    try:
        if isinstance(action, Action):
            raw = tuple(action)
        elif isinstance(action, (int, np.integer)):
            raw = (int(action), 0.0, 0.0)
        else:
            raw = tuple(np.asarray(action, dtype=object).ravel().tolist())
        if not 1 <= len(raw) <= 3:
            raise InvalidAction(f"an action has 1 to 3 fields (type, power, direction), got {len(raw)}")
        kind_value = raw[0]
        if isinstance(kind_value, float) and kind_value.is_integer():
            kind_value = int(kind_value)
        if isinstance(kind_value, bool) or not isinstance(kind_value, (int, np.integer)):
            raise InvalidAction(f"action type must be an integer 0..5, got {kind_value!r}")
        if not 0 <= int(kind_value) < NUM_ACTION_TYPES:
            raise InvalidAction(f"unknown action type {int(kind_value)} (0..5: DASH TURN TACKLE KICK CATCH NOOP)")
        kind = ActionType(int(kind_value))
        power = _finite(raw[1], "power") if len(raw) > 1 else 0.0
        direction = _finite(raw[2], "direction") if len(raw) > 2 else 0.0
    except InvalidAction as error:
        return NOOP, str(error)
    except Exception as error:  # anything else a client could send: never let it escape
        return NOOP, f"unreadable action {action!r}: {error}"
    reason = None
    clipped_power = min(max(power, POWER_RANGE[0]), POWER_RANGE[1])
    clipped_direction = min(max(direction, ANGLE_RANGE[0]), ANGLE_RANGE[1])
    if clipped_power != power or clipped_direction != direction:
        reason = f"{kind.name} parameters clipped to power [-100, 100], direction [-180, 180]"
    return Action(kind, clipped_power, clipped_direction), reason


def server_commands(commands: np.ndarray, world) -> np.ndarray:
    """The server commands HFO's Python API sends for sanitized HFO actions (one row per player of
    ``world``, a ``sim.world.World``), which is what ``World.step`` executes. HFO's API goes through
    librcsc's ``ActionEffector`` (rcsc/player/action_effector.cpp), which changes four commands
    before they reach rcssserver:

    - TURN is the angle to turn by: sent as ``angle * (1 + inertia_moment * speed)``, bounded to
      the server's moment range and rounded to 0.001 (``setTurn``); the server divides by the same
      factor, so the body turns by the angle asked for, up to the moment's bound.
    - DASH: the direction is rounded to ``dash_angle_step`` and the power cut to the stamina left
      (without the server's ``extra_stamina``) and to what keeps the speed at ``player_speed_max``
      (``setDash``, ``conserve_dash_power``), then rounded to 0.001.
    - KICK is not sent when the ball is not kickable (``PlayerAgent::doKick``): it becomes NOOP.
      Its power is bounded to [0, max_power] (a negative power kicks with 0, not backwards: the
      server's own range is [-100, 100]) and rounded to 0.001 (``setKick``).
    - CATCH has no direction: it aims at the ball turned by the catch area's diagonal
      (``setCatch``), whatever direction the action had.

    TACKLE and NOOP go out as they are. Returns a new array; ``commands`` is left alone.
    """
    return world.server_commands(commands)
