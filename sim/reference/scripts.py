"""Scripted seats for recording golden traces: small closed-loop programs on HFO's high-level features.

A ``Script`` is a ``Policy`` that plays a list of steps per trial; each step looks at the decoded
state (``View``: own position, body angle, the ball and the other players, in the server's global
coordinates) and returns an action, or ``None`` when it is finished and the next step takes over the
same cycle. The scripts only need to be reproducible (HFO with ``--deterministic --fullstate`` is):
what the server executed is read back from its logs, not from the script.

HFO's high-level features (HFO ``src/highlevel_feature_extractor.cpp``) give the player's own x, y and
body angle, the ball's x and y, whether the ball is kickable, and each teammate's and opponent's x, y
and uniform number, each scaled to [-1, 1] over the half pitch plus 10% margins; the defense sees the
pitch rotated by 180 degrees (librcsc's world model puts every team on the left).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from sim.actions import NOOP, Action, Catch, Dash, Kick, Tackle, Turn
from sim.policy import Policy, SeatSpec

HALF_LENGTH, HALF_WIDTH = 52.5, 34.0
KICKABLE_DISTANCE = 0.3 + 0.7 + 0.085  #: player_size + kickable_margin + ball_size


def _unscale(value: float, low: float, high: float) -> float:
    return (float(value) + 1.0) / 2.0 * (high - low) + low


def _angle(degrees: float) -> float:
    return (degrees + 180.0) % 360.0 - 180.0


@dataclass
class View:
    """The decoded high-level state, global coordinates (offense attacks x = +52.5)."""

    position: np.ndarray
    body: float  #: degrees
    ball: np.ndarray
    ball_velocity: np.ndarray  #: from the last two cycles' ball positions
    kickable: bool
    teammates: list[np.ndarray]
    opponents: list[np.ndarray]
    cycle: int  #: cycles this seat has acted in this trial

    def direction_to(self, point) -> float:
        """The angle of ``point`` relative to the body, degrees."""
        delta = np.asarray(point, dtype=float) - self.position
        return _angle(math.degrees(math.atan2(delta[1], delta[0])) - self.body)

    def distance_to(self, point) -> float:
        return float(np.hypot(*(np.asarray(point, dtype=float) - self.position)))


def decode(observation: np.ndarray, spec: SeatSpec) -> tuple[np.ndarray, float, np.ndarray, bool, list, list]:
    """Own position, body, ball, kickable, teammates and opponents from a high-level vector."""
    tx, ty = 0.1 * HALF_LENGTH, 0.1 * HALF_WIDTH
    offense = spec.team == "offense"
    x_low, x_high = (-tx, HALF_LENGTH + tx) if offense else (-HALF_LENGTH - tx, tx)
    y_low, y_high = -HALF_WIDTH - ty, HALF_WIDTH + ty
    sign = 1.0 if offense else -1.0

    def point(ix: int, iy: int) -> np.ndarray:
        return sign * np.array([_unscale(observation[ix], x_low, x_high), _unscale(observation[iy], y_low, y_high)])

    body = math.degrees(_unscale(observation[2], -math.pi, math.pi)) + (0.0 if offense else 180.0)
    mates_at = 10 + 3 * spec.teammates  # after each teammate's goal, nearest-opponent and pass angles
    teammates = [point(mates_at + 3 * k, mates_at + 3 * k + 1) for k in range(spec.teammates)]
    opponents_at = 10 + 6 * spec.teammates
    opponents = [point(opponents_at + 3 * k, opponents_at + 3 * k + 1) for k in range(spec.opponents)]
    return point(0, 1), _angle(body), point(3, 4), bool(observation[5] > 0), teammates, opponents


Step = Callable[[View], Action | None]


class Script(Policy):
    """Plays ``trials[k]`` (a list of steps) in trial ``k``; NOOP once the steps run out.

    ``lead`` NOOPs come first in trial 0: HFO's first trial starts during a stoppage, and whether an
    agent's first command lands in it or in the next cycle depends on timing; after NOOPs the first
    show of the game log is the placement, whichever it was."""

    name = "script"

    def __init__(self, trials: Sequence[Sequence[Step]], lead: int = 2):
        self.trials = [list(steps) for steps in trials]
        self.lead = lead
        self.trial = -1

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        self.spec = spec
        self.trial += 1
        steps = self.trials[self.trial] if self.trial < len(self.trials) else []
        if self.trial == 0 and self.lead:
            steps = [wait(self.lead), *steps]
        self.steps = [_fresh(step) for step in steps]
        self.cycle = 0
        self.last_ball: np.ndarray | None = None

    def act(self, observation: np.ndarray) -> Action:
        position, body, ball, kickable, mates, opponents = decode(observation, self.spec)
        velocity = np.zeros(2) if self.last_ball is None else ball - self.last_ball
        self.last_ball = ball
        view = View(position, body, ball, velocity, kickable, mates, opponents, self.cycle)
        self.cycle += 1
        while self.steps:
            action = self.steps[0](view)
            if action is not None:
                return action
            self.steps.pop(0)
        return NOOP


def _fresh(step):
    """Steps with a counter are classes: a new instance per trial keeps trials independent."""
    return step.copy() if hasattr(step, "copy") else step


# -- steps ----------------------------------------------------------------------------------------
class Repeat:
    """The same action for ``cycles`` cycles."""

    def __init__(self, action: Action, cycles: int):
        self.action, self.cycles, self.done = action, cycles, 0

    def copy(self):
        return Repeat(self.action, self.cycles)

    def __call__(self, view: View) -> Action | None:
        if self.done >= self.cycles:
            return None
        self.done += 1
        return self.action


def actions(*sequence: Action) -> list[Repeat]:
    return [Repeat(action, 1) for action in sequence]


def wait(cycles: int) -> Repeat:
    return Repeat(NOOP, cycles)


class Approach:
    """Turn to the ball and dash to it until it is kickable (and, with ``gap``, until the gap
    between the player's and the ball's surfaces is at most ``gap``)."""

    def __init__(self, power: float = 100.0, gap: float | None = None, tolerance: float = 8.0, limit: int = 200):
        self.power, self.gap, self.tolerance, self.limit, self.done = power, gap, tolerance, limit, 0

    def copy(self):
        return Approach(self.power, self.gap, self.tolerance, self.limit)

    def __call__(self, view: View) -> Action | None:
        self.done += 1
        distance = view.distance_to(view.ball)
        close = view.kickable and (self.gap is None or distance - 0.385 <= self.gap)
        if close or self.done > self.limit:
            return None
        direction = view.direction_to(view.ball)
        if abs(direction) > self.tolerance and distance > 0.4:
            return Turn(direction)
        return Dash(min(self.power, max(15.0, 60.0 * (distance - 0.3))), 0.0)


class KickTo:
    """One kick sending the ball towards ``target`` (skipped when the ball is not kickable)."""

    def __init__(self, target, power: float):
        self.target, self.power, self.done = np.asarray(target, dtype=float), power, False

    def copy(self):
        return KickTo(self.target, self.power)

    def __call__(self, view: View) -> Action | None:
        if self.done or not view.kickable:
            return None
        self.done = True
        delta = self.target - view.ball
        return Kick(self.power, _angle(math.degrees(math.atan2(delta[1], delta[0])) - view.body))


class FaceBall:
    """Turn so that the ball is at ``offset`` degrees from the body (one turn command)."""

    def __init__(self, offset: float = 0.0):
        self.offset, self.done = offset, False

    def copy(self):
        return FaceBall(self.offset)

    def __call__(self, view: View) -> Action | None:
        if self.done:
            return None
        self.done = True
        return Turn(_angle(view.direction_to(view.ball) - self.offset))


class Face:
    """Turn towards a point (one turn command)."""

    def __init__(self, target):
        self.target, self.done = np.asarray(target, dtype=float), False

    def copy(self):
        return Face(self.target)

    def __call__(self, view: View) -> Action | None:
        if self.done:
            return None
        self.done = True
        return Turn(view.direction_to(self.target))


class WaitBall:
    """NOOP until the ball moves slower than ``speed`` (m/cycle), at most ``limit`` cycles."""

    def __init__(self, speed: float = 0.05, limit: int = 80):
        self.speed, self.limit, self.done = speed, limit, 0

    def copy(self):
        return WaitBall(self.speed, self.limit)

    def __call__(self, view: View) -> Action | None:
        self.done += 1
        if self.done > 2 and (np.hypot(*view.ball_velocity) < self.speed or self.done > self.limit):
            return None
        return NOOP


class Towards:
    """Run at a moving target (``target(view)``: a point) for ``cycles`` cycles: turn when it is more
    than ``tolerance`` off, else dash."""

    def __init__(self, target: Callable[[View], np.ndarray], cycles: int, power: float = 100.0, tolerance=10.0):
        self.target, self.cycles, self.power, self.tolerance, self.done = target, cycles, power, tolerance, 0

    def copy(self):
        return Towards(self.target, self.cycles, self.power, self.tolerance)

    def __call__(self, view: View) -> Action | None:
        if self.done >= self.cycles:
            return None
        self.done += 1
        direction = view.direction_to(self.target(view))
        if abs(direction) > self.tolerance:
            return Turn(direction)
        return Dash(self.power, 0.0)


class CatchWhen:
    """The goalie's CATCH every cycle while ``condition(view)`` holds, for at most ``cycles``
    cycles; NOOP before the condition first holds."""

    def __init__(self, condition: Callable[[View], bool], cycles: int):
        self.condition, self.cycles, self.done = condition, cycles, 0

    def copy(self):
        return CatchWhen(self.condition, self.cycles)

    def __call__(self, view: View) -> Action | None:
        if self.done >= self.cycles:
            return None
        self.done += 1
        return Catch() if self.condition(view) else NOOP


def tackle(direction: float) -> Repeat:
    return Repeat(Tackle(direction), 1)
