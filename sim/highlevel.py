"""HFO's high-level action set, played as low-level commands decided from the agent's own view.

HFO's agents can ask for agent2d behaviours instead of dash, turn and kick (HFO ``src/agent.cpp``,
``Agent::actionImpl``): the offense MOVE, SHOOT, PASS(unum), DRIBBLE; the defense MOVE,
REDUCE_ANGLE_TO_GOAL, MARK_PLAYER(unum), DEFEND_GOAL, GO_TO_BALL, REORIENT; CATCH (the goalie) and
NOOP for both. Each behaviour gives one body command per cycle. Here each is rewritten from the
behaviour HFO calls (HFO's own functions and the librcsc / agent2d code they use; the sources are
named at each rule and in docs/FIDELITY.md, "High-level actions"), deciding from the agent's
low-level feature vector only (``View``: its perception in the noisy setting, the true state with
``fullstate``), and played as one ``sim.actions.Action`` per cycle.

A ``HighLevelAction`` is ``(type, unum)``: ``type`` is HFO's action number (``hfo.MOVE == 8``, ...),
``unum`` the Touchline uniform number (1..n in its team) of the teammate to pass to or the opponent
to mark, 0 otherwise. ``Controller(spec).command(action, observation)`` is the low-level command a
seat plays for it this cycle. ``sim.hfo.HFOGame.step`` takes high- and mid-level actions for any
seat and plays them through a controller of its own for the seat, with what a defender believes of
the other players (``believed_players``): one path for ``run_trials``, the envs and the match
server. A ``HighLevelPolicy`` returns high-level actions from ``decide`` (and ``act``), so it runs
wherever a policy runs; the real HFO's driver (``sim.reference.driver``) sends ``decide``'s action to
HFO as HFO's own high-level action instead. ``discrete_actions(spec)`` flattens a seat's set for a
``Discrete`` space (PASS and MARK_PLAYER: one entry per teammate or opponent).

HFO's mid-level set (KICK_TO, MOVE_TO, DRIBBLE_TO, INTERCEPT; HFO ``src/agent.cpp:283-311``) is here
too: a ``MidLevelAction`` ``(type, x, y, speed)`` with HFO's normalised parameters
(``mid_level_point``), played by the same ``Controller.command``.

Every kick of SHOOT, PASS, KICK_TO and DRIBBLE's shot is librcsc's ``Body_SmartKick`` (``sim.smart_kick``:
the first kick of a sequence of up to three, or ``Body_HoldBall2008`` when none gets the speed).
What is simplified (docs/FIDELITY.md): reach times use a straight-line dash model
(``reach_cycles``) instead of librcsc's intercept table; MOVE's formation (HFO's ``formations-dt``
Delaunay tables) is a fixed offset from the ball; the neck and view stay Touchline's perception's.
"""

from __future__ import annotations

import bisect
import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from sim import features as F
from sim.actions import NOOP, Action, Catch, Dash, Kick, Tackle, Turn
from sim.geometry import PITCH
from sim.params import ServerParams
from sim.perception import BALL_POS_VALID, NECK_STILL, NEVER_SEEN
from sim.policy import Policy, SeatSpec
from sim.smart_kick import Kicker, Situation
from sim.world import normalize_angle

GOAL_X, POST_Y = PITCH.half_length, PITCH.goal_half_width


class HighLevelType(IntEnum):
    """HFO's numbers of its high-level actions (HFO ``src/common.hpp``, ``hfo.py``)."""

    MOVE = 8
    SHOOT = 9
    PASS = 10
    DRIBBLE = 11
    CATCH = 12
    NOOP = 13
    REDUCE_ANGLE_TO_GOAL = 15
    MARK_PLAYER = 16
    DEFEND_GOAL = 17
    GO_TO_BALL = 18
    REORIENT = 19


class HighLevelAction(NamedTuple):
    """One high-level action: HFO's type number and, for PASS and MARK_PLAYER, the Touchline uniform
    number of the teammate or opponent (1..n in that team)."""

    type: int
    unum: int = 0

    @property
    def name(self) -> str:
        kind = HighLevelType(self.type).name
        return f"{kind}({self.unum})" if self.type in (HighLevelType.PASS, HighLevelType.MARK_PLAYER) else kind


MOVE = HighLevelAction(HighLevelType.MOVE)
SHOOT = HighLevelAction(HighLevelType.SHOOT)
DRIBBLE = HighLevelAction(HighLevelType.DRIBBLE)
CATCH = HighLevelAction(HighLevelType.CATCH)
HIGH_NOOP = HighLevelAction(HighLevelType.NOOP)
REDUCE_ANGLE_TO_GOAL = HighLevelAction(HighLevelType.REDUCE_ANGLE_TO_GOAL)
DEFEND_GOAL = HighLevelAction(HighLevelType.DEFEND_GOAL)
GO_TO_BALL = HighLevelAction(HighLevelType.GO_TO_BALL)
REORIENT = HighLevelAction(HighLevelType.REORIENT)


def pass_to(unum: int) -> HighLevelAction:
    """PASS to the teammate with Touchline uniform number ``unum``."""
    return HighLevelAction(HighLevelType.PASS, int(unum))


def mark(unum: int) -> HighLevelAction:
    """MARK_PLAYER: the opponent with Touchline uniform number ``unum``."""
    return HighLevelAction(HighLevelType.MARK_PLAYER, int(unum))


#: the types each team may use (HFO's manual, "Applicable Actions"; CATCH works for the goalie only)
OFFENSE_TYPES = (HighLevelType.MOVE, HighLevelType.SHOOT, HighLevelType.PASS, HighLevelType.DRIBBLE, HighLevelType.NOOP)
DEFENSE_TYPES = (
    HighLevelType.MOVE,
    HighLevelType.REDUCE_ANGLE_TO_GOAL,
    HighLevelType.MARK_PLAYER,
    HighLevelType.DEFEND_GOAL,
    HighLevelType.GO_TO_BALL,
    HighLevelType.REORIENT,
    HighLevelType.CATCH,
    HighLevelType.NOOP,
)


class MidLevelType(IntEnum):
    """HFO's numbers of its mid-level actions (HFO ``src/common.hpp:26-29``)."""

    KICK_TO = 4
    MOVE_TO = 5
    DRIBBLE_TO = 6
    INTERCEPT = 7


class MidLevelAction(NamedTuple):
    """One mid-level action with HFO's parameters: ``x`` and ``y`` HFO's normalised target in
    [-1, 1] (``mid_level_point``), ``speed`` KICK_TO's first ball speed in [0, 3] m/cycle."""

    type: int
    x: float = 0.0
    y: float = 0.0
    speed: float = 0.0

    @property
    def name(self) -> str:
        kind = MidLevelType(self.type)
        if kind == MidLevelType.INTERCEPT:
            return kind.name
        if kind == MidLevelType.KICK_TO:
            return f"KICK_TO({self.x:.3g}, {self.y:.3g}, {self.speed:.3g})"
        return f"{kind.name}({self.x:.3g}, {self.y:.3g})"


def kick_to(x: float, y: float, speed: float) -> MidLevelAction:
    """KICK_TO the normalised point ``(x, y)`` at ``speed`` m/cycle."""
    return MidLevelAction(MidLevelType.KICK_TO, float(x), float(y), float(speed))


def move_to(x: float, y: float) -> MidLevelAction:
    """MOVE_TO the normalised point ``(x, y)``."""
    return MidLevelAction(MidLevelType.MOVE_TO, float(x), float(y))


def dribble_to(x: float, y: float) -> MidLevelAction:
    """DRIBBLE_TO the normalised point ``(x, y)``."""
    return MidLevelAction(MidLevelType.DRIBBLE_TO, float(x), float(y))


INTERCEPT = MidLevelAction(MidLevelType.INTERCEPT)
#: each mid-level type's parameters (HFO ``src/common.hpp``, ``NumParams``)
MID_LEVEL_PARAMETERS = {
    MidLevelType.KICK_TO: ("x", "y", "speed"),
    MidLevelType.MOVE_TO: ("x", "y"),
    MidLevelType.DRIBBLE_TO: ("x", "y"),
    MidLevelType.INTERCEPT: (),
}
#: KICK_TO's speed range (HFO ``src/common.hpp:26``)
KICK_TO_SPEED = (0.0, 3.0)


def mid_level_point(x: float, y: float, team: str) -> np.ndarray:
    """HFO's normalised mid-level target as a team-frame point (``FeatureExtractor::absoluteXPos``
    and ``absoluteYPos``, HFO ``src/feature_extractor.cpp:281-294``): x in [-1, 1] spans the
    attacked half and 10% more on each side (-5.25..57.75 m for the offense; for the defense, whose
    frame has its own goal at -52.5, -57.75..5.25 m), y the pitch's width and 10% more on each side
    (-37.4..37.4 m)."""
    tolerance_x, tolerance_y = 0.1 * PITCH.half_length, 0.1 * PITCH.half_width
    if team == "offense":
        low, high = -tolerance_x, PITCH.half_length + tolerance_x
    else:
        low, high = -PITCH.half_length - tolerance_x, tolerance_x
    edge = PITCH.half_width + tolerance_y
    return np.array([low + (x + 1.0) / 2.0 * (high - low), -edge + (y + 1.0) / 2.0 * 2.0 * edge])


def is_mid_level(action) -> bool:
    """Whether ``action`` names a mid-level type (a ``MidLevelAction`` or a sequence whose first
    number is 4..7)."""
    if isinstance(action, MidLevelAction):
        return True
    if isinstance(action, (HighLevelAction, int, np.integer, str, bytes)):
        return False
    try:
        first = action[0]
        return float(first) == int(first) and int(first) in {int(t) for t in MidLevelType}
    except (TypeError, ValueError, IndexError, KeyError, OverflowError):
        return False


def as_mid_level(action) -> MidLevelAction:
    """``action`` as a ``MidLevelAction``: one, or ``(type, x, y, speed)`` (the parameters a type
    does not use may be left out). ``x`` and ``y`` are clipped to [-1, 1] and the speed to [0, 3].
    Raises ``ValueError`` naming the problem."""
    try:
        values = [float(v) for v in np.asarray(tuple(action), dtype=np.float64).ravel()]
    except (TypeError, ValueError):
        raise ValueError(f"a mid-level action is (type, x, y, speed), got {action!r}") from None
    if not values or values[0] != int(values[0]) or int(values[0]) not in {int(t) for t in MidLevelType}:
        names = ", ".join(f"{t.name} {int(t)}" for t in MidLevelType)
        raise ValueError(f"mid-level actions are {names}; got {action!r}")
    kind = MidLevelType(int(values[0]))
    needed = MID_LEVEL_PARAMETERS[kind]
    if len(values) - 1 < len(needed) or len(values) > 4:
        raise ValueError(f"{kind.name} takes ({', '.join(needed) or 'nothing'}), got {action!r}")
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"a mid-level action's parameters must be finite, got {action!r}")
    x, y, speed = (values[1:] + [0.0, 0.0, 0.0])[:3]
    x, y = min(max(x, -1.0), 1.0), min(max(y, -1.0), 1.0)
    speed = min(max(speed, KICK_TO_SPEED[0]), KICK_TO_SPEED[1])
    used = [value if name in needed else 0.0 for name, value in (("x", x), ("y", y), ("speed", speed))]
    return MidLevelAction(kind, *used)


def _teammate_unums(spec: SeatSpec) -> list[int]:
    return [unum for unum in range(1, spec.teammates + 2) if unum != spec.unum]


def discrete_actions(spec: SeatSpec) -> list[HighLevelAction]:
    """A seat's high-level set as a list, for a ``Discrete`` space. Offense: MOVE, SHOOT, DRIBBLE,
    NOOP, then PASS to each teammate (by uniform number); defense: MOVE, REDUCE_ANGLE_TO_GOAL,
    DEFEND_GOAL, GO_TO_BALL, REORIENT, CATCH, NOOP, then MARK_PLAYER of each opponent. Every seat of a
    team gets a list of the same length."""
    if spec.team == "offense":
        return [MOVE, SHOOT, DRIBBLE, HIGH_NOOP, *(pass_to(u) for u in _teammate_unums(spec))]
    marks = [mark(u) for u in range(1, spec.opponents + 1)]
    return [MOVE, REDUCE_ANGLE_TO_GOAL, DEFEND_GOAL, GO_TO_BALL, REORIENT, CATCH, HIGH_NOOP, *marks]


def as_high_level(action, spec: SeatSpec) -> HighLevelAction:
    """``action`` as a ``HighLevelAction`` of ``spec``'s team: a ``HighLevelAction``, a
    ``(type, unum)`` pair or a bare type number. Raises ``ValueError`` naming the problem."""
    try:
        values = (action,) if isinstance(action, (int, np.integer)) else tuple(action)
        kind, unum = (int(values[0]), int(values[1]) if len(values) > 1 else 0)
        if len(values) > 2 or kind != values[0] or unum != (values[1] if len(values) > 1 else 0):
            raise ValueError
    except (TypeError, ValueError, IndexError, OverflowError):
        raise ValueError(f"a high-level action is (type, unum) with HFO's type numbers, got {action!r}") from None
    allowed = OFFENSE_TYPES if spec.team == "offense" else DEFENSE_TYPES
    if kind not in {int(t) for t in allowed}:
        names = ", ".join(f"{t.name} {int(t)}" for t in allowed)
        raise ValueError(f"{spec.team} high-level actions are {names}; got type {kind}")
    kind = HighLevelType(kind)
    if kind == HighLevelType.PASS and unum not in _teammate_unums(spec):
        raise ValueError(f"PASS needs a teammate's uniform number {_teammate_unums(spec)}, got {unum}")
    if kind == HighLevelType.MARK_PLAYER and not 1 <= unum <= spec.opponents:
        raise ValueError(f"MARK_PLAYER needs an opponent's uniform number 1..{spec.opponents}, got {unum}")
    return HighLevelAction(kind, unum if kind in (HighLevelType.PASS, HighLevelType.MARK_PLAYER) else 0)


# -- the agent's view --------------------------------------------------------------------------------
class View:
    """Readable accessors over one low-level vector (team frame: attacking x = +52.5). Positions
    are numpy pairs; everything is computed from the vector alone."""

    def __init__(
        self,
        observation: np.ndarray,
        spec: SeatSpec,
        believed: dict | None = None,
        last_ball: tuple[np.ndarray, int] | None = None,
    ):
        self.o = o = observation
        self.believed = believed
        #: where the seat last believed the ball (team frame) and how many cycles ago it saw it
        #: (``last_ball_position``), kept after the vector calls the ball invalid
        self.last_ball = last_ball
        self.layout = F.LowLevelLayout(spec.teammates, spec.opponents)
        self.body = math.degrees(math.atan2(o[F.SELF_BODY_SIN], o[F.SELF_BODY_COS]))
        # own position, from the direction and distance of the pitch centre
        heading = math.radians(self.body) + math.atan2(o[F.PITCH_CENTRE], o[F.PITCH_CENTRE + 1])
        d = F.distance_from_proximity(o[F.PITCH_CENTRE + 2])
        self.position = np.array([-d * math.cos(heading), -d * math.sin(heading)])

    @property
    def velocity(self) -> np.ndarray:
        """Own velocity (team frame): the speed, and the body's direction seen from the velocity
        (HFO's self velocity angle, ``sin(body - velocity direction)``)."""
        o = self.o
        if o[F.SELF_VELOCITY_VALID] <= 0:
            return np.zeros(2)
        speed = F.denormalize(o[F.SELF_SPEED], *F.SELF_SPEED_RANGE)
        direction = math.radians(self.body) - math.atan2(o[F.SELF_VELOCITY_ANGLE_SIN], o[F.SELF_VELOCITY_ANGLE_COS])
        return np.array([speed * math.cos(direction), speed * math.sin(direction)])

    def situation(self) -> Situation:
        """What ``sim.smart_kick.Kicker`` reads: self, ball and the known opponents."""
        return Situation(
            self.position,
            self.velocity,
            self.body,
            self.ball,
            self.ball_velocity,
            bool(self.o[F.BALL_VELOCITY_VALID] > 0),
            self.numbered("opponents"),
        )

    def angle(self, index: int) -> float:
        """Relative direction (degrees) of the (sin, cos) pair at ``index``."""
        return math.degrees(math.atan2(self.o[index], self.o[index + 1]))

    @property
    def kickable(self) -> bool:
        return self.o[F.KICKABLE] > 0

    @property
    def ball_known(self) -> bool:
        return self.o[F.BALL_POSITION_VALID] > 0

    def where(self, angle_index: int, proximity_index: int) -> np.ndarray:
        """Team-frame position of an object seen at the given angle pair and proximity."""
        heading = math.radians(self.body) + math.atan2(self.o[angle_index], self.o[angle_index + 1])
        d = F.distance_from_proximity(self.o[proximity_index])
        return self.position + (d * math.cos(heading), d * math.sin(heading))

    @property
    def ball(self) -> np.ndarray:
        """The ball's position: from the vector, or the last believed one when the vector has none."""
        if self.last_ball is not None and not self.ball_known:
            return self.last_ball[0]
        return self.where(F.BALL_ANGLE_SIN, F.BALL_PROXIMITY)

    @property
    def ball_velocity(self) -> np.ndarray:
        o = self.o
        if o[F.BALL_VELOCITY_VALID] <= 0:
            return np.zeros(2)
        speed = F.denormalize(o[F.BALL_SPEED], *F.BALL_SPEED_RANGE)
        return np.array([speed * o[F.BALL_VELOCITY_COS], speed * o[F.BALL_VELOCITY_SIN]])

    def players(self, group: str) -> list[np.ndarray]:
        """Known positions of teammates or opponents, closest first."""
        if self.believed is not None:
            return [position for _, position, _ in self.numbered(group)]
        count = self.layout.teammates if group == "teammates" else self.layout.opponents
        start = self.layout.teammate if group == "teammates" else self.layout.opponent
        found = []
        for k in range(count):
            base = start(k)
            if not self.o[base : base + 3].any():
                continue
            found.append(self.where(base, base + 2))
        return found

    def numbered(self, group: str) -> list[tuple[int, np.ndarray, float]]:
        """Known teammates or opponents as (HFO uniform number or -1, position, body angle), closest
        first (the feature vector gives numbers as ``unum / 100``, -1 when unknown), or the
        ``believed`` players the view was made with (``believed_players``)."""
        if self.believed is not None:
            return sorted(self.believed[group], key=lambda entry: _length(entry[1] - self.position))
        count = self.layout.teammates if group == "teammates" else self.layout.opponents
        start = self.layout.teammate if group == "teammates" else self.layout.opponent
        number = self.layout.teammate_unum if group == "teammates" else self.layout.opponent_unum
        found = []
        for k in range(count):
            base = start(k)
            if not self.o[base : base + 3].any():
                continue
            value = self.o[number(k)]
            unum = int(round(value * 100)) if value > 0 else -1
            body = math.degrees(math.atan2(self.o[base + 3], self.o[base + 4]))  # global, team frame
            found.append((unum, self.where(base, base + 2), body))
        return found

    def direction_to(self, point) -> float:
        """Relative direction (degrees) from the body to a team-frame point."""
        return normalize_angle(
            math.degrees(math.atan2(point[1] - self.position[1], point[0] - self.position[0])) - self.body
        )


def believed_players(perception, seat: int) -> dict:
    """What seat ``seat`` believes of the other players (``sim.perception.Perception``'s memories:
    those remembered within ``memory_cycles`` and identified), in its team's frame, as ``View``'s
    ``believed``: ``{"teammates": [...], "opponents": [...]}`` of (HFO uniform number, position, body
    angle; ``View`` sorts them closest first). HFO's behaviours read librcsc's world model, which knows the players of
    the whole pitch; HFO's low-level vector lists only those of x > 0 in the agent's frame
    (``LowLevelFeatureExtractor``), none of the offense for a defender, so the envs give the
    controllers this instead."""
    offense = perception.offense
    team_defense = seat >= offense
    sign, flip = (-1.0, 180.0) if team_defense else (1.0, 0.0)
    ages, identified = perception.memory_age[seat], perception.identified[seat]
    memory_cycles = perception.params.memory_cycles
    found = {"teammates": [], "opponents": []}
    for j in range(1, perception.num_players + 1):
        if j == seat + 1 or ages[j] >= memory_cycles or not identified[j]:
            continue
        group = "teammates" if (j - 1 >= offense) == team_defense else "opponents"
        position = sign * perception.memory_position[seat, j]
        body = (perception.memory_body[seat, j] + flip + 180.0) % 360.0 - 180.0
        found[group].append((int(perception.unums[j - 1]), position, float(body)))
    return found


def last_ball_position(perception, seat: int) -> tuple[np.ndarray, int] | None:
    """Where seat ``seat`` last believed the ball, in its team's frame, and its count (cycles since
    it saw it; 1000 once a ghost is forgotten), however long ago (None if it never saw it):
    librcsc's ``BallObject`` keeps its position when its count runs past the validity window
    (``BallObject::setGhost`` sets only the count), and HFO's MOVE goes by it (``Bhv_BasicMove``)."""
    age = int(perception.memory_age[seat, 0])
    if age >= NEVER_SEEN:
        return None
    return (-1.0 if seat >= perception.offense else 1.0) * perception.memory_position[seat, 0], age


def _length(vector) -> float:
    return math.hypot(vector[0], vector[1])


def face_then_dash(view: View, target_direction: float, power: float = 100.0, tolerance: float = 20.0):
    """Turn when the target is far off the body direction (dashing sideways is slow), else dash."""
    if abs(target_direction) > tolerance:
        return Turn(target_direction)
    return Dash(power, target_direction)


# -- skills ------------------------------------------------------------------------------------------
class Skills:
    """The librcsc body skills the behaviours share, on ``params`` (rcssserver's defaults)."""

    def __init__(self, params: ServerParams | None = None):
        p = self.params = params or ServerParams()
        self.kickable_area = p.player_size + p.ball_size + p.kickable_margin
        self.catchable_area = math.hypot(p.catchable_area_l, p.catchable_area_w / 2)
        #: a player's top speed: the dash's acceleration at full power over the speed it keeps
        self.speed = min(p.player_speed_max, p.dash_power_rate * p.max_power / (1.0 - p.player_decay))
        distances, covered = [0.0], 0.0
        for k in range(1, 61):
            covered += self.speed * (1.0 - p.player_decay**k)
            distances.append(covered)
        self._dash_distances = distances

    def ball_at(self, ball, velocity, cycles: int) -> np.ndarray:
        """Where a free ball is after ``cycles`` (``inertia_n_step_point``)."""
        decay = self.params.ball_decay
        return ball + velocity * (1.0 - decay**cycles) / (1.0 - decay)

    def dash_distance(self, steps: int) -> float:
        """How far a player from rest gets in ``steps`` full dashes (the speed approaches
        ``self.speed`` geometrically with ``player_decay``)."""
        return self._dash_distances[steps] if steps < len(self._dash_distances) else math.inf

    def steps_to(self, distance: float) -> int:
        """Dashes to cover ``distance`` from rest (``PlayerType::cyclesToReachDistance``: none up to
        1 mm, and 1 mm of slack on the table)."""
        return 0 if distance <= 0.001 else bisect.bisect_left(self._dash_distances, distance - 0.001)

    def reach_cycles(self, position, ball, velocity, control: float, turn: bool = False, limit: int = 30) -> int:
        """The first cycle at which a player at ``position`` can have a ball that moves freely from
        ``ball`` within ``control`` (one turn first with ``turn``); ``limit + 1`` when never.
        Stands in for librcsc's intercept table (``InterceptTable::selfReachCycle`` and the
        teammates' and opponents')."""
        px, py = float(position[0]), float(position[1])
        bx, by, vx, vy = float(ball[0]), float(ball[1]), float(velocity[0]), float(velocity[1])
        table, decay = self._dash_distances, self.params.ball_decay
        for cycle in range(limit + 1):
            gap = math.hypot(bx - px, by - py) - control
            if gap <= 0.0 or bisect.bisect_left(table, gap) + (1 if turn and cycle > 0 else 0) <= cycle:
                return cycle
            bx, by, vx, vy = bx + vx, by + vy, vx * decay, vy * decay
        return limit + 1

    def kick_rate(self, view: View) -> float:
        """The share of a kick's power that reaches the ball where it is (``Player::kick``)."""
        p = self.params
        offset = view.ball - view.position
        gap = max(0.0, _length(offset) - p.player_size - p.ball_size)
        dir_diff = abs(normalize_angle(math.degrees(math.atan2(offset[1], offset[0])) - view.body))
        return p.kick_power_rate * max(0.0, 1.0 - 0.25 * dir_diff / 180.0 - 0.25 * gap / p.kickable_margin)

    def kick_velocity(self, view: View, velocity) -> Action:
        """One kick that gives the ball ``velocity`` (team frame) as nearly as one kick can: the
        needed push if it is within reach, else the fastest ball along the wanted direction
        (``KickTable::calc_max_velocity``), else the strongest push along it."""
        p = self.params
        rate = self.kick_rate(view)
        current = view.ball_velocity
        push = np.asarray(velocity, dtype=float) - current
        most = min(p.ball_accel_max, rate * p.max_power)
        if _length(push) > most and most > 0:
            speed = _length(velocity)
            unit = np.asarray(velocity) / max(speed, 1e-9)
            along = float(unit @ current)
            discriminant = along**2 - float(current @ current) + most**2
            if discriminant >= 0:
                push = (along + math.sqrt(discriminant)) * unit - current
            else:
                push = unit * most
        power = min(p.max_power, _length(push) / rate) if rate > 0 else p.max_power
        direction = normalize_angle(math.degrees(math.atan2(push[1], push[0])) - view.body)
        return Kick(power, direction)

    def go_to_point(self, view: View, target, dist_thr: float, power: float = 100.0) -> Action | None:
        """``Body_GoToPoint(target, dist_thr, power)``: None within ``dist_thr`` (librcsc's
        "already there", which its callers treat as a failure), else a turn towards the point when it
        is more than 15 degrees off the body (or further for a near point: ``asin(dist_thr / d)``),
        else a dash at it, eased near the point so as not to overshoot."""
        offset = np.asarray(target, dtype=float) - view.position
        distance = _length(offset)
        if distance < dist_thr:
            return None
        direction = view.direction_to(target)
        threshold = max(15.0, math.degrees(math.asin(min(1.0, dist_thr / distance))))
        if abs(direction) > threshold:
            return Turn(direction)
        needed = distance * (1.0 - self.params.player_decay) / self.params.dash_power_rate
        return Dash(min(power, max(needed, 20.0)), direction)

    def intercept(self, view: View) -> Action:
        """``Body_Intercept``: run to where the ball can first be reached (the player's reach
        cycle on the ball's free path), facing it first when it is more than 35 degrees off."""
        ball, velocity = view.ball, view.ball_velocity
        cycle = self.reach_cycles(view.position, ball, velocity, self.kickable_area - 0.2)
        target = self.ball_at(ball, velocity, min(cycle, 30))
        if _length(target - view.position) < 0.5:
            target = ball + velocity
        return face_then_dash(view, view.direction_to(target), tolerance=35.0)


# -- the behaviours ----------------------------------------------------------------------------------
class Shot(NamedTuple):
    target: np.ndarray
    speed: float
    one_kick: bool
    goalie_never_reach: bool
    opponent_never_reach: bool
    angle: float  #: the ball's direction of travel (degrees, team frame)


#: ``Controller.look`` when the behaviour asks for no view or neck of its own (HFO's defaults)
NO_LOOK = (-1, -1)

#: the course a trial's SHOOT kicks when it finds none before it has found any (``Controller.reset``):
#: what HFO's ``ShootGenerator`` vector then usually holds, the first course of an earlier chance
#: (the agent's process keeps it from trial to trial): with ``HFOConfig.carry = "run"``,
#: 535 of 646 such kicks in 300 trials (scripted high-level policy against the goalie, seed 4;
#: ``python bench/stale_shots.py``) were at ``ball_speed_max``, 88% at a target 5.0-5.64 m off the
#: centre, mostly at -y (the first target, the post moved in)
STALE_SHOT = Shot(np.array([GOAL_X, -(POST_Y - 1.5)]), 3.0, False, False, False, 0.0)


class Controller:
    """One seat's high-level actions as low-level commands. ``command(action, observation)`` is
    this cycle's command; the controller keeps DRIBBLE's queued dashes between cycles (agent2d's
    intention), so use one per seat and ``reset`` it at every trial."""

    def __init__(self, spec: SeatSpec | None = None, params: ServerParams | None = None):
        self.skills = Skills(params)
        self.kicker = Kicker(params)
        self.spec = spec
        self._queue: list[Action] = []
        if spec is not None:
            self.reset(spec)

    def reset(self, spec: SeatSpec, carry: bool = False) -> None:
        """Ready for a new trial of seat ``spec``. ``carry`` keeps what HFO's agent process keeps
        from the trials before (``HFOConfig.carry = "run"``): the stale course SHOOT kicks when it
        finds none (``_stale``), else ``STALE_SHOT``, and whether its action-chain graph exists
        (``_chain_ready``: made by its first DRIBBLE)."""
        self.spec = spec
        self._queue = []
        self.look = NO_LOOK  #: the view and neck this cycle's behaviour asks for (``Perception.request_look``)
        if not carry or not hasattr(self, "_stale"):
            self._stale = STALE_SHOT
            self._chain_ready = False
        offense, defense = (
            (spec.teammates + 1, spec.opponents) if spec.team == "offense" else (spec.opponents, spec.teammates + 1)
        )
        mine, theirs = F.hfo_unums(offense, defense)
        if spec.team == "defense":
            mine, theirs = theirs, mine
        #: Touchline uniform number -> HFO's, for teammates and opponents
        self.mate_numbers = dict(enumerate(mine, start=1))
        self.opponent_numbers = dict(enumerate(theirs, start=1))

    def command(
        self,
        action,
        observation: np.ndarray,
        believed: dict | None = None,
        last_ball: tuple[np.ndarray, int] | None = None,
    ) -> Action:
        """The low-level command that plays ``action`` this cycle from ``observation`` (the seat's
        low-level feature vector) and, when given, the seat's ``believed_players`` (else the
        players the vector lists) and ``last_ball`` (``last_ball_position``: MOVE goes by it when
        the vector has no ball). Raises ``ValueError`` for an action the seat cannot take."""
        if self.spec is None:
            raise RuntimeError("the controller has no seat: call reset(spec) first")
        if is_mid_level(action):
            action = as_mid_level(action)
            self._queue = []
            return self.mid_level(action, View(np.asarray(observation, dtype=np.float64), self.spec, believed))
        action = as_high_level(action, self.spec)
        queued, self._queue = self._queue, []
        self.look = NO_LOOK
        view = View(np.asarray(observation, dtype=np.float64), self.spec, believed, last_ball)
        kind = action.type
        if kind == HighLevelType.NOOP:
            return NOOP  # HFO's NOOP: no body command
        if kind == HighLevelType.REORIENT:
            return self.reorient(view)
        if kind == HighLevelType.MOVE and (view.ball_known or last_ball is not None):
            # HFO's MOVE is Bhv_BasicMove whatever the ball's validity (agent.cpp actionImpl, doMove):
            # it goes by librcsc's ball position, stale or not
            return self.move(view)
        if kind == HighLevelType.DRIBBLE:
            self._chain_ready = True  # doDribble's ActionChainHolder::update, whatever it then does (agent.cpp 922)
        if not view.ball_known:  # the other behaviours need the ball (HFO's "Applicable Actions")
            return NOOP
        if kind == HighLevelType.SHOOT:
            return self.shoot(view)
        if kind == HighLevelType.PASS:
            return self.pass_to(view, self.mate_numbers[action.unum])
        if kind == HighLevelType.DRIBBLE:
            return self.dribble(view, queued)
        if kind == HighLevelType.CATCH:
            return Catch(view.direction_to(view.ball))
        if kind == HighLevelType.REDUCE_ANGLE_TO_GOAL:
            return self.reduce_angle_to_goal(view)
        if kind == HighLevelType.MARK_PLAYER:
            return self.mark_player(view, self.opponent_numbers[action.unum])
        if kind == HighLevelType.DEFEND_GOAL:
            return self.defend_goal(view)
        return self.go_to_ball(view)  # GO_TO_BALL

    # -- the mid-level set ---------------------------------------------------------------------------
    def mid_level(self, action: MidLevelAction, view: View) -> Action:
        """HFO's mid-level actions (``Agent::actionImpl``, HFO ``src/agent.cpp:283-311``), each one
        command this cycle: KICK_TO ``Body_SmartKick(target, speed, 0.99 speed, 3)`` (NOOP without
        the ball), MOVE_TO ``Body_GoToPoint(target, 0.25, max dash power)`` (NOOP once there),
        DRIBBLE_TO ``Body_Dribble(target, 1.0, max dash power, 2)`` (``dribble_to``), INTERCEPT
        ``Body_Intercept`` (``intercept``). The behaviours that need the ball's position play NOOP
        when the seat does not know it."""
        target = mid_level_point(action.x, action.y, self.spec.team)
        if not view.ball_known and action.type != MidLevelType.MOVE_TO:
            return NOOP
        if action.type == MidLevelType.KICK_TO:
            if not view.kickable:
                return NOOP  # Body_SmartKick: "not ball kickable", no command
            return self.kicker.smart_kick(view.situation(), target, action.speed, action.speed * 0.99, 3)[1]
        if action.type == MidLevelType.MOVE_TO:
            return self.skills.go_to_point(view, target, 0.25) or NOOP
        if action.type == MidLevelType.DRIBBLE_TO:
            return self.dribble_to(view, target)
        return self.intercept(view)

    def intercept(self, view: View) -> Action:
        """``Body_Intercept2009::execute`` (librcsc ``rcsc/action/body_intercept2009.cpp:61``): with
        the ball kickable (reach cycle 0, no dash) a turn to the face point ``(50.5, 0.75 y)``
        (``Body_TurnToPoint``); else run to where the ball can first be reached
        (``Skills.intercept``)."""
        if view.kickable:
            face = np.array([50.5, view.position[1] * 0.75])
            return Turn(view.direction_to(face))
        return self.skills.intercept(view)

    def dribble_to(self, view: View, target) -> Action:
        """``Body_Dribble2008(target, 1.0, max dash power, 2)`` (librcsc
        ``rcsc/action/body_dribble2008.cpp``), its main line: without the ball ``Body_Intercept``
        (``execute``, :111); within 1 m of where the player's inertia takes it, ``Body_HoldBall2008``
        (``doAction``, :166); facing more than ``max(15, atan(1 / distance))`` degrees off the
        target, a turn when the ball stays kickable through it (``doTurnOnly``), else the ball
        stopped (``doTurn``'s last resort, :242); a dash when the ball is still kickable after it
        (``canKickAfterDash``); else the kick that puts the ball ahead of the body where the player
        meets it after the kick cycle and two dashes (``doKickDashes``, :932). Left out: the dodge
        of close opponents and the searches that mix kicks, turns and dashes
        (``doKickTurnsDash``, ``doKickDashesWithBall``)."""
        if not view.kickable:
            return self.skills.intercept(view)
        p, s = self.skills.params, self.skills
        situation = view.situation()
        if not situation.ball_velocity_known:
            return self.kicker.stop_ball(situation)
        me, velocity = view.position, view.velocity
        inertia = me + velocity / (1.0 - p.player_decay)
        offset = np.asarray(target, dtype=float) - inertia
        distance = _length(offset)
        if distance < 1.0:
            return self.kicker.hold_ball(situation, np.asarray(target, dtype=float))
        turn = normalize_angle(math.degrees(math.atan2(offset[1], offset[0])) - view.body)
        if abs(turn) >= max(15.0, math.degrees(math.atan2(1.0, distance))):
            me_next, ball_next = me + velocity, view.ball + view.ball_velocity
            margin = s.kickable_area - _length(velocity) * p.player_rand - _length(view.ball_velocity) * p.ball_rand
            if _length(ball_next - me_next) < margin - 0.15:
                return Turn(turn)
            return self.kicker.stop_ball(situation)
        body = np.array([math.cos(math.radians(view.body)), math.sin(math.radians(view.body))])
        # one dash from here: the ball still kickable after it (canKickAfterDash)
        after = me + velocity + body * min(p.max_power * p.dash_power_rate, p.player_speed_max)
        if _length(view.ball + view.ball_velocity - after) < s.kickable_area - 0.15:
            return Dash(p.max_power, 0.0)
        # the kick cycle (inertia only), then two full dashes
        position, speed_vector = me + velocity, velocity * p.player_decay
        for _ in range(2):
            speed_vector = speed_vector + body * p.max_power * p.dash_power_rate
            if _length(speed_vector) > p.player_speed_max:
                speed_vector = speed_vector * (p.player_speed_max / _length(speed_vector))
            position = position + speed_vector
            speed_vector = speed_vector * p.player_decay
        control = math.sqrt(max(0.0, s.kickable_area**2 - (p.player_size + p.ball_size + 0.2) ** 2)) - 0.2
        control -= min(0.6, _length(position - me) * 0.05)
        meet = position + body * control
        first = (meet - view.ball) * (1.0 - p.ball_decay) / (1.0 - p.ball_decay**3)
        return s.kick_velocity(view, first)

    # -- offense -------------------------------------------------------------------------------------
    def shoot_courses(self, view: View, consider_distance: bool) -> list[Shot]:
        """``ShootGenerator::generate`` (HFO ``src/chain_action/shoot_generator.cpp``): 25 targets
        along the goal mouth (each post moved in by ``min(1.5, 0.6 + 0.042 d)``); for each, the
        slowest first speed from ``max((d + 5)(1 - ball_decay), one-kick speed, 1.5)`` up by 0.3 to
        ``ball_speed_max`` that reaches the goal in one cycle or that no opponent in front of the
        course (within 90 degrees of it, ``x`` beyond the penalty line less 30 m, ``|y|`` within the
        penalty box's half width) can take on the way (``createShoot``: ``maybeGoalieCatch`` for
        the goalie, ``opponentCanReach`` for the others), noting whether one may just reach it. None
        when the ball is not kickable, and with ``consider_distance`` beyond 30 m of the goal
        (``Bhv_StrictCheckShoot``'s check). The first course of a non-empty list is kept
        (``_stale``), as HFO's vector keeps it after it is cleared."""
        if not view.kickable:
            return []
        p, s = self.skills.params, self.skills
        goal = np.array([GOAL_X, 0.0])
        if consider_distance and _length(view.position - goal) > 30.0:
            return []
        ball, velocity = view.ball, view.ball_velocity
        left, right = np.array([GOAL_X, -POST_Y]), np.array([GOAL_X, POST_Y])
        left[1] += min(1.5, 0.6 + _length(left - ball) * 0.042)
        right[1] -= min(1.5, 0.6 + _length(right - ball) * 0.042)
        opponents = [
            o
            for o in view.numbered("opponents")
            if o[1][0] >= PITCH.penalty_box_x - 30.0 and abs(o[1][1]) <= PITCH.penalty_box_half_width
        ]
        rate = s.kick_rate(view)
        courses = []
        for k in range(25):
            target = left + (0.0, (right[1] - left[1]) * k / 24)
            offset = target - ball
            distance = _length(offset)
            unit = offset / max(distance, 1e-9)
            angle = math.degrees(math.atan2(unit[1], unit[0]))
            ahead = [o for o in opponents if abs(normalize_angle(view.direction_to(o[1]) + view.body - angle)) <= 90.0]
            one_kick = self._max_speed(unit, velocity, rate)
            speed = max((distance + 5.0) * (1.0 - p.ball_decay), max(one_kick, 1.5))
            while True:
                last = speed > p.ball_speed_max - 0.001
                speed = min(speed, p.ball_speed_max)
                steps = self._ball_steps(distance, speed)
                reach = (
                    [self._can_reach(o, ball, unit * speed, steps, o[0] == 1, view.position) for o in ahead]
                    if steps > 1
                    else []
                )
                if all(r < 2 for r in reach):
                    goalie_maybe = any(r == 1 for r, o in zip(reach, ahead, strict=True) if o[0] == 1)
                    other_maybe = any(r == 1 for r, o in zip(reach, ahead, strict=True) if o[0] != 1)
                    one = speed <= one_kick + 0.001
                    courses.append(Shot(target, speed, one, not goalie_maybe, not other_maybe, angle))
                    break
                if last:
                    break
                speed += 0.3
        if courses:
            self._stale = courses[0]
        return courses

    def _max_speed(self, unit, velocity, rate) -> float:
        """The fastest ball along ``unit`` one kick gives (``KickTable::calc_max_velocity``)."""
        p = self.skills.params
        most = min(p.ball_accel_max, rate * p.max_power)
        along = float(unit @ velocity)
        discriminant = along**2 - float(velocity @ velocity) + most**2
        return min(p.ball_speed_max, along + math.sqrt(discriminant)) if discriminant >= 0 else 0.0

    def _ball_steps(self, distance: float, speed: float) -> int:
        """Cycles a ball kicked at ``speed`` needs to travel ``distance`` (its first speed makes
        every course's ball get there)."""
        decay = self.skills.params.ball_decay
        left = 1.0 - distance * (1.0 - decay) / speed
        if left <= 0.0:
            return 100
        return max(1, math.ceil(math.log(left) / math.log(decay) - 1e-9))

    def _can_reach(self, opponent, ball, velocity, steps: int, goalie: bool, me) -> int:
        """``ShootGenerator::maybeGoalieCatch`` (``goalie``) and ``opponentCanReach``
        (``shoot_generator.cpp``): 2 when the opponent (at its believed position, standing, seen
        this cycle) takes the ball in one of the cycles before it arrives, 1 when it may just
        reach it, else 0. Never when it stands over 1 m behind the ball's start along the course;
        else from the cycle its top speed could first cover its distance off the course
        (``FieldAnalyzer::estimate_min_reach_cycle``). The goalie: within its control area (the
        catchable area in the penalty box, else the kickable area) and 0.15 m, its distance in
        the box less 2% of its distance from the kicker ``me`` (``seen_dist_noise``), or in
        ``n_step`` moves over the distance less 0.9 control areas by ``cycle`` in the box and
        ``cycle - 1`` outside; "may reach" is ``cycle + 1`` in the box. Others: within the
        kickable area, or over the distance less 0.8 of it by ``cycle - 1``; "may reach" is
        ``cycle + 1``. ``n_step`` is the dashes (``cyclesToReachDistance``), plus a turn and a
        cycle when the ball is more than ``max(15, asin(thr / distance))`` degrees off the body,
        a backward dash counting as straight within 5 m (``predict_player_turn_cycle``)."""
        s = self.skills
        _, position, body = opponent
        px, py = float(position[0]), float(position[1])
        decay = s.params.ball_decay
        bx, by, vx, vy = float(ball[0]), float(ball[1]), float(velocity[0]), float(velocity[1])
        speed = math.hypot(vx, vy)
        ux, uy = (vx / speed, vy / speed) if speed > 0.0 else (1.0, 0.0)
        along = (px - bx) * ux + (py - by) * uy
        if along < -1.0:
            return 0
        first = max(1, math.floor(abs(-(px - bx) * uy + (py - by) * ux) / s.speed))
        box_x, box_y = PITCH.penalty_box_x, PITCH.penalty_box_half_width
        seen_noise = 0.02 * math.hypot(px - float(me[0]), py - float(me[1])) if goalie else 0.0
        back_dash = s.params.min_dash_power < -s.params.max_power + 1.0
        maybe = 0
        for cycle in range(first, steps):
            grown = (1.0 - decay**cycle) / (1.0 - decay)
            x, y = bx + vx * grown, by + vy * grown
            if goalie and x > GOAL_X:
                break
            in_box = x > box_x and abs(y) < box_y
            distance = math.hypot(x - px, y - py)
            if goalie:
                control = s.catchable_area if in_box else s.kickable_area
                if in_box:
                    distance -= seen_noise
                if distance - control - 0.15 < 0.001:
                    return 2
                dash = (distance - control * 0.9) * 0.999 if cycle > 1 else distance
                threshold = control + 0.1
            else:
                control = s.kickable_area
                if distance - control < 0.001:
                    return 2
                dash = distance - control * 0.8 if cycle > 1 else distance
                threshold = control
            n_dash = s.steps_to(dash)
            if n_dash > cycle:
                continue
            off = abs((math.degrees(math.atan2(y - py, x - px)) - body + 180.0) % 360.0 - 180.0)
            if back_dash and distance < 5.0 and off > 90.0:
                off = abs(off - 180.0)
            margin = 180.0 if threshold >= distance else max(15.0, math.degrees(math.asin(threshold / distance)))
            n_step = n_dash + (2 if off > margin else 0)  # a standing player turns any angle at once
            bonus = (0 if in_box else -1) if goalie else -1
            if n_step <= cycle + bonus:
                return 2
            if n_step <= cycle + 1 and (in_box or not goalie):
                maybe = 1
        return maybe

    def _shot(self, view: View, consider_distance: bool) -> Shot | None:
        """The best of ``shoot_courses`` by ``ShootGenerator::evaluateCourses``: 1, +50 for one
        kick, +100 if the goalie never reaches it, +100 if no other opponent does, times a goalie
        rate (one less a Gaussian of the angle between the ball's path and the goalie, sigma 1
        degree when it never reaches it, else 10) and, for a target beyond 8 m, a rate for aiming
        wide (a Gaussian of ``|y| - 4`` m, sigma ``goal_half_width - 1.5``)."""
        courses = self.shoot_courses(view, consider_distance)
        if not courses:
            return None
        ball = view.ball
        goalie = next((o for o in view.numbered("opponents") if o[0] == 1), None)
        goalie_angle = None
        if goalie is not None:
            offset = goalie[1] - ball
            goalie_angle = math.degrees(math.atan2(offset[1], offset[0]))
        best, best_score = None, -1.0
        for course in courses:
            score = 1.0 + 50.0 * course.one_kick + 100.0 * course.goalie_never_reach
            score += 100.0 * course.opponent_never_reach
            if goalie_angle is not None:
                variance = 1.0 if course.goalie_never_reach else 100.0
                difference = abs(normalize_angle(course.angle - goalie_angle))
                score *= 1.0 - math.exp(-(difference**2) / (2.0 * variance))
            if _length(course.target - ball) > 8.0:
                wide = max(0.0, abs(course.target[1]) - 4.0)
                score *= math.exp(-(wide**2) / (2.0 * (POST_Y - 1.5) ** 2))
            if score > best_score:
                best, best_score = course, score
        return best

    def shoot(self, view: View) -> Action:
        """``Agent::doSmartKick``: the best course of ``ShootGenerator`` (``shoot_courses``,
        scored as ``evaluateCourses``) kicked by ``Body_SmartKick(target, speed, 0.99 speed, 3)``
        (``sim.smart_kick``: the first kick of a sequence of up to three, or ``Body_HoldBall2008``
        when none gets 99% of the speed; HFO ``src/agent.cpp:869-878``). With no
        course (every speed caught) HFO's code reads the empty list's ``end()``; here the ball is
        kicked as the stale course says (``_stale``: the first course of the last non-empty list
        this trial, or with ``reset(carry=True)`` of the trials before too, as HFO's agent
        process keeps it; before any, ``STALE_SHOT``). NOOP without the ball."""
        if not view.kickable:
            return NOOP
        shot = self._shot(view, consider_distance=False)
        if shot is None:  # HFO dereferences the empty list's end: the last first course, or zeros
            shot = self._stale
        return self.kicker.smart_kick(view.situation(), shot.target, shot.speed, shot.speed * 0.99, 3)[1]

    def pass_to(self, view: View, hfo_unum: int) -> Action:
        """``Agent::doPassTo`` (``Force_Pass::get_pass_to_player``, HFO ``src/bhv_force_pass.cpp``):
        the ball kicked at the teammate's seen position so that it arrives at 1.5 m/cycle (at most
        ``ball_speed_max`` first), by ``Body_SmartKick(target, speed, 0.96 speed, 3)``
        (``bhv_force_pass.cpp:74``; ``Body_HoldBall2008`` when no sequence gets the speed). NOOP
        without the ball or when the teammate is not seen (HFO: "does nothing if ... the requested
        teammate is not detected")."""
        if not view.kickable:
            return NOOP
        mate = next((m for m in view.numbered("teammates") if m[0] == hfo_unum), None)
        if mate is None:
            return NOOP
        distance = _length(mate[1] - view.ball)
        speed = 1.5 + distance * (1.0 - self.skills.params.ball_decay)
        return self.kicker.smart_kick(view.situation(), mate[1], speed, speed * 0.96, 3)[1]

    def dribble(self, view: View, queued: list[Action]) -> Action:
        """``Agent::doDribble``. First ``doPreprocess``: its ``doShoot`` (``Bhv_StrictCheckShoot``,
        ``strict_check_shoot``: the best course within 30 m of the goal, if any) and its queued
        intention (the dashes of the last dribble, played while the ball is not kickable). Then ``ActGen_ShortDribble``
        (``ShortDribbleGenerator::createCourses``): 16 directions every 22.5 degrees, each with no
        turn or one (when more than 20 degrees off the body), a kick and 4 down to 2 dashes; the ball
        is kicked so that it stops at the player's trap point (``player_size + 0.2 kickable_margin +
        ball_size`` ahead of where the dashes take it), with the power one kick has, inside the pitch
        by 1 m, out of every opponent's reach for those cycles (``checkOpponent``). The courses are
        scored by agent2d's field evaluator (``evaluate_state``: the ball's x plus
        ``max(0, 40 - distance to the goal)``). With no course, the command the failed shot left
        (its ``Body_HoldBall2008``), else none (NOOP)."""
        if not view.kickable:
            if queued:
                self._queue = queued[1:]
                return queued[0]
            return NOOP
        shot, held = self.strict_check_shoot(view)
        if shot is not None:
            return shot
        course = self._short_dribble(view)
        if course is None:
            return held or NOOP
        kick, plan = course
        self._queue = plan
        return kick

    def strict_check_shoot(self, view: View) -> tuple[Action | None, Action | None]:
        """``Bhv_StrictCheckShoot::execute`` (HFO ``src/chain_action/bhv_strict_check_shoot.cpp:
        53-131``): the best course within 30 m, in one kick at the fastest speed one kick gives when
        that is 99% of the course's, else by ``Body_SmartKick(target, speed, 0.99 speed, 3)``. The
        shot's command, or None and the hold-ball command a failed smart kick issued (librcsc's
        agent keeps it unless a later behaviour issues another)."""
        shot = self._shot(view, consider_distance=True)
        if shot is None:
            return None, None
        situation = view.situation()
        rate = self.kicker.self_kick_rate(situation)
        one = _length(self.kicker.max_velocity(shot.angle, rate, situation.ball_velocity))
        if one > shot.speed * 0.99:
            sequence, command = self.kicker.smart_kick(situation, shot.target, one, one * 0.99 - 0.0001, 1)
            if sequence is not None:
                return command, None
        sequence, command = self.kicker.smart_kick(situation, shot.target, shot.speed, shot.speed * 0.99, 3)
        return (command, None) if sequence is not None else (None, command)

    def _short_dribble(self, view: View):
        p, s = self.skills.params, self.skills
        ball, velocity, me = view.ball, view.ball_velocity, view.position
        rate = s.kick_rate(view)
        most = min(p.ball_accel_max, rate * p.max_power)
        opponents = view.players("opponents")
        goal = np.array([GOAL_X, 0.0])
        trap = p.player_size + 0.2 * p.kickable_margin + p.ball_size
        best, best_score = None, -math.inf
        for k in range(16):
            angle = -180.0 + 22.5 * k
            turn = abs(normalize_angle(angle - view.body)) > 20.0
            unit = np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])
            for dashes in (4, 3, 2):
                steps = 1 + int(turn) + dashes
                point = me + unit * s.dash_distance(dashes) + unit * trap
                if abs(point[0]) > GOAL_X - 1.0 or abs(point[1]) > PITCH.half_width - 1.0:
                    continue
                first = (point - ball) * (1.0 - p.ball_decay) / (1.0 - p.ball_decay**steps)
                push = first - velocity
                if _length(push) > most or _length(first) > p.ball_speed_max:
                    continue
                if any(_length(o - point) - s.kickable_area <= s.dash_distance(steps) for o in opponents):
                    continue
                score = point[0] + max(0.0, 40.0 - _length(goal - point))
                if score > best_score:
                    relative = normalize_angle(angle - view.body)
                    plan = ([Turn(relative)] if turn else []) + [Dash(100.0, 0.0)] * dashes
                    best, best_score = (s.kick_velocity(view, first), plan), score
                break  # the longest run that works, as the generator keeps
        return best

    def move(self, view: View) -> Action:
        """``Agent::doMove`` = ``Bhv_BasicMove`` (HFO ``src/bhv_basic_move.cpp``): tackle when
        ``Bhv_BasicTackle(0.8, 80)`` would (an opponent at the ball, success above 0.8); intercept
        when no teammate has the ball and it reaches the ball within 3 cycles, or first among its
        team and less than 3 cycles after the opponents; else go to its formation position
        (``Body_GoToPoint`` with ``dist_thr = max(1, 0.1 * ball distance)``), or turn to the ball
        when there. The formation is a fixed offset from the ball here (``home``)."""
        s = self.skills
        if not view.ball_known and view.last_ball is not None and view.last_ball[1] >= BALL_POS_VALID:
            # no valid ball: librcsc's intercept table is empty (InterceptTable::update), every reach
            # 1000, so Bhv_BasicMove intercepts, and Body_Intercept2009 without a solution goes to the
            # ball's final point (body_intercept2009.cpp 77: Body_GoToPoint(final, 2.0, max power)),
            # doing nothing once there. Its neck and view are Neck_OffensiveInterceptNeck's: no neck
            # command until the agent process has its action-chain graph (ActionChainHolder::
            # initialized(), made by its first DRIBBLE), then with the ball invalid a normal view, wide
            # when the ball is more than max_neck + 42 degrees off the body, and Neck_ScanField
            # (neck_offensive_intercept_neck.cpp 149-190 and 243-268; Neck_TurnToBallOrScan)
            if self._chain_ready:
                self.look = (2 if abs(view.direction_to(view.ball)) - 90.0 > 42.0 else 1, -1)
            else:
                self.look = (-1, int(NECK_STILL))
            return s.go_to_point(view, view.ball, 2.0) or NOOP
        ball, velocity, me = view.ball, view.ball_velocity, view.position
        opponents = view.players("opponents")
        mates = view.players("teammates")
        held_by_opponent = any(_length(o - ball) < s.kickable_area for o in opponents)
        if not view.kickable and held_by_opponent and self.tackle_probability(view) >= 0.8:
            return Tackle(view.direction_to((GOAL_X, 0.0)))
        mate_has_it = any(_length(m - ball) < s.kickable_area for m in mates)
        mine = s.reach_cycles(me, ball, velocity, s.kickable_area, turn=True)
        mate_min = min((s.reach_cycles(m, ball, velocity, s.kickable_area) for m in mates), default=1000)
        opponent_min = min((s.reach_cycles(o, ball, velocity, s.kickable_area) for o in opponents), default=1000)
        if not mate_has_it and (mine <= 3 or (mine <= mate_min and mine < opponent_min + 3)):
            return s.intercept(view)
        target = self.home(view)
        going = s.go_to_point(view, target, max(1.0, 0.1 * _length(ball - me)))
        if going is not None:
            return going
        return Turn(view.direction_to(ball))  # Body_TurnToBall

    def home(self, view: View) -> np.ndarray:
        """The formation position ``Strategy::getPosition`` gives, simplified: the offense spread
        across the pitch 5 m ahead of the ball (seat k of n at ``(k - (n - 1) / 2) 12`` m of
        lateral offset), the defense on the line from its goal to the ball, at 60% of the way for the
        goalie's teammates and 5% for the goalie, spread the same way."""
        ball = view.ball
        spec = self.spec
        size = spec.teammates + 1
        lateral = (spec.unum - 1 - (size - 1) / 2.0) * 12.0
        if spec.team == "offense":
            x = min(ball[0] + 5.0, GOAL_X - 8.0)
            y = ball[1] * 0.5 + lateral
        else:
            goal = np.array([-GOAL_X, 0.0])
            share = 0.05 if spec.goalie else 0.6
            x, y = goal + share * (ball - goal)
            y += 0.0 if spec.goalie else lateral * 0.5
        return np.array([x, float(np.clip(y, -PITCH.half_width + 2.0, PITCH.half_width - 2.0))])

    def tackle_probability(self, view: View) -> float:
        """rcssserver's tackle success for the ball's place relative to the body (``Player::tackle``):
        ``1 - ((x / tackle_dist)^e + (|y| / tackle_width)^e)`` in front, 0 behind."""
        p = self.skills.params
        offset = view.ball - view.position
        body = math.radians(view.body)
        x = offset[0] * math.cos(body) + offset[1] * math.sin(body)
        y = -offset[0] * math.sin(body) + offset[1] * math.cos(body)
        if x <= -p.tackle_back_dist or x > p.tackle_dist or abs(y) > p.tackle_width:
            return 0.0
        reach = p.tackle_dist if x > 0 else max(p.tackle_back_dist, 1e-9)
        return max(0.0, 1.0 - ((abs(x) / reach) ** p.tackle_exponent + (abs(y) / p.tackle_width) ** p.tackle_exponent))

    def reorient(self, view: View) -> Action:
        """``Agent::doReorient``: without the ball's position, ``Bhv_NeckBodyToBall`` (turn the body
        to where the ball was last seen; here a 60-degree search turn, since the vector keeps no
        last position once the ball is invalid); with it, nothing to do (no queued intention)."""
        if not view.ball_known:
            return Turn(60.0)
        return NOOP

    # -- defense -------------------------------------------------------------------------------------
    def reduce_angle_to_goal(self, view: View) -> Action:
        """``Agent::doReduceAngleToGoal``: of the gaps the teammates between the ball and its goal
        leave in the goal (seen from the ball), the widest; go (``Body_GoToPoint``, 0.25 m) to the
        point of the segment 90% of the way from the gap's ends towards the ball, divided in the
        ratio of their squared distances to the ball."""
        ball = view.ball
        post_top, post_bottom = np.array([-GOAL_X, POST_Y]), np.array([-GOAL_X, -POST_Y])
        between = []
        for mate in view.players("teammates"):
            if mate[0] >= ball[0]:
                continue
            ys = [self._line_y(post, ball, mate[0]) for post in (post_top, post_bottom)]
            if min(ys) < mate[1] < max(ys):
                between.append(mate)
        between.sort(key=lambda m: m[1])
        ends = [post_bottom, *between, post_top]
        widest, first, second = 0.0, post_bottom, post_top
        for a, b in zip(ends[:-1], ends[1:], strict=True):
            angle_a = math.atan2(ball[1] - a[1], ball[0] - a[0])
            angle_b = math.atan2(ball[1] - b[1], ball[0] - b[0])
            opening = abs(normalize_angle(math.degrees(angle_a - angle_b)))
            if opening > widest:
                widest, first, second = opening, a, b
        near = 0.9
        end1 = first * (1 - near) + ball * near
        end2 = second * (1 - near) + ball * near
        d1, d2 = float(np.sum((end1 - ball) ** 2)), float(np.sum((end2 - ball) ** 2))
        ratio = d2 / max(d1 + d2, 1e-12)
        target = end1 * ratio + end2 * (1 - ratio)
        return self.skills.go_to_point(view, target, 0.25) or NOOP

    @staticmethod
    def _line_y(a, b, x: float) -> float:
        if abs(b[0] - a[0]) < 1e-9:
            return float(a[1])
        return float(a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]))

    def mark_player(self, view: View, hfo_unum: int) -> Action:
        """``Agent::doMarkPlayer``: the kicker is an opponent within 5 m of the ball (preferring one
        other than the marked player); go (0.25 m) to 10% of the way from the marked opponent to the
        kicker. NOOP when the opponent or a kicker is not known, or the marked one is the kicker."""
        ball = view.ball
        kicker, marked = None, None
        for unum, position, _ in view.numbered("opponents"):
            if _length(position - ball) < 5.0 and (kicker is None or kicker[0] != hfo_unum):
                kicker = (unum, position)
            if unum == hfo_unum:
                marked = position
        if marked is None or kicker is None or kicker[0] == hfo_unum or np.allclose(kicker[1], marked):
            return NOOP
        target = marked + (kicker[1] - marked) * 0.1
        return self.skills.go_to_point(view, target, 0.25) or NOOP

    def defend_goal(self, view: View) -> Action:
        """``Agent::doDefendGoal``: go (0.25 m) to the point of the line ``goal_area_length`` in
        front of its goal, between the posts' y, divided in the ratio of the squared distances of its
        ends to the ball."""
        ball = view.ball
        x = -GOAL_X + PITCH.goal_area_length
        end1, end2 = np.array([x, POST_Y]), np.array([x, -POST_Y])
        d1, d2 = float(np.sum((end1 - ball) ** 2)), float(np.sum((end2 - ball) ** 2))
        ratio = d2 / max(d1 + d2, 1e-12)
        target = end1 * ratio + end2 * (1 - ratio)
        return self.skills.go_to_point(view, target, 0.25) or NOOP

    def go_to_ball(self, view: View) -> Action:
        """``Agent::doGoToBall``: ``Body_GoToPoint(ball, 0.25, max power)``."""
        return self.skills.go_to_point(view, view.ball, 0.25) or NOOP


class HighLevelPolicy(Policy):
    """A policy that decides in HFO's high-level actions: subclasses implement ``decide``, which
    returns a ``HighLevelAction`` (or ``(type, unum)``) for the seat's low-level observation. ``act``
    returns it as a ``HighLevelAction``, which the game plays through the seat's controller
    (``sim.hfo.HFOGame.play_high_level``, with what a defender believes of the other players), the
    same in ``run_trials``, the envs and the match server; ``last`` is the last action decided."""

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        super().reset(spec, seed)
        if spec is not None and spec.features != "low":
            raise ValueError(f"a high-level policy reads the low-level features, not {spec.features!r}")
        self.last: HighLevelAction | None = None

    def decide(self, observation: np.ndarray) -> HighLevelAction:
        raise NotImplementedError

    def act(self, observation: np.ndarray) -> HighLevelAction:
        self.last = as_high_level(self.decide(observation), self.spec)
        return self.last


class LowLevelOf(Policy):
    """A ``HighLevelPolicy`` whose actions leave as low-level commands, played by a controller of
    its own from the observation alone: for a seat that takes only low-level commands (a network
    seat granted the low-level set) or a label that must be one (a DAgger labeler). A defender's
    controller then sees only the players its vector lists; the game's own controller
    (``HFOGame.play_high_level``) also knows what it believes of the others."""

    def __init__(self, inner: HighLevelPolicy, params: ServerParams | None = None):
        self.inner = inner
        self.params = params
        self.controller: Controller | None = None

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        super().reset(spec, seed)
        self.inner.reset(spec, seed)
        self.controller = Controller(spec, self.params)

    def act(self, observation: np.ndarray) -> Action:
        return self.controller.command(self.inner.act(observation), observation)


def low_level_of(policy: Policy, params: ServerParams | None = None) -> Policy:
    """``policy`` as one that returns low-level commands (``LowLevelOf`` for a high-level one)."""
    return LowLevelOf(policy, params) if isinstance(policy, HighLevelPolicy) else policy


__all__ = [
    "CATCH",
    "Controller",
    "DEFEND_GOAL",
    "DEFENSE_TYPES",
    "DRIBBLE",
    "GO_TO_BALL",
    "HIGH_NOOP",
    "HighLevelAction",
    "HighLevelPolicy",
    "HighLevelType",
    "INTERCEPT",
    "LowLevelOf",
    "MID_LEVEL_PARAMETERS",
    "MOVE",
    "MidLevelAction",
    "MidLevelType",
    "OFFENSE_TYPES",
    "REDUCE_ANGLE_TO_GOAL",
    "REORIENT",
    "SHOOT",
    "Skills",
    "View",
    "discrete_actions",
    "as_mid_level",
    "dribble_to",
    "face_then_dash",
    "is_mid_level",
    "kick_to",
    "low_level_of",
    "mark",
    "mid_level_point",
    "move_to",
    "pass_to",
]
