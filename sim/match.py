"""A full match: rcssserver's normal referees on Touchline's engine.

An HFO trial is one attack judged by ``HFORef``; a match is two teams of up to 11 playing halves
under the referees that rcssserver runs when it is not in HFO mode (``src/referee.cpp``, rewritten
here, each rule with the function it follows). The engine is the same ``sim.world.World``: a
match is another loop over it, ``Match.step``, which is rcssserver's ``Stadium::step`` around the
world's two halves (``World.actuate``, ``World.advance``).

Coordinates are rcssserver's: the left team defends the goal at ``x = -52.5`` for the whole match
(rcssserver never swaps the sides at half time; the kick-off alternates). Seats ``0..left-1`` are
the left team's players by uniform number, the right team's follow; each team's first seat is its
goalie when the rules say it has one.

The referees, in rcssserver's order (``Stadium::Stadium`` pushes them so): ``TimeRef`` (halves,
extra halves, time over), ``BallStuckRef`` (a drop ball when the ball stays in a 3 m circle for
``drop_ball_time`` cycles), ``OffsideRef``, ``FreeKickRef`` (set plays restarted, opponents kept
9.15 m away, free-kick faults, goal kicks), ``TouchRef`` (goals, kick-ins, corner kicks, goal
kicks), ``CatchRef`` (the goalie's catch: its area and the back-pass rule). They hear of every
kick, tackle, catch and touch of the ball as the world executes it and judge the state after each
cycle; ``FoulRef`` (a tackle that charges an opponent on the ball). Not built (docs/MATCHES.md):
yellow and red cards, ``PenaltyRef`` (penalty shoot-outs), heterogeneous player types, and a foul
flag in Touchline's action set (the referee takes one: ``Match.tackle_taken(seat, foul=True)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numba import njit

from sim.actions import ActionType
from sim.config import ConfigError, check_ranges, ranged
from sim.params import ServerParams
from sim.world import World

EPS = 1.0e-10  # rcssserver's EPS (src/utility.h)


class PlayMode(IntEnum):
    """rcssserver's play modes (``src/types.h`` ``PlayMode``), numbered as there."""

    NULL = 0
    BEFORE_KICK_OFF = 1
    TIME_OVER = 2
    PLAY_ON = 3
    KICK_OFF_L = 4
    KICK_OFF_R = 5
    KICK_IN_L = 6
    KICK_IN_R = 7
    FREE_KICK_L = 8
    FREE_KICK_R = 9
    CORNER_KICK_L = 10
    CORNER_KICK_R = 11
    GOAL_KICK_L = 12
    GOAL_KICK_R = 13
    AFTER_GOAL_L = 14
    AFTER_GOAL_R = 15
    DROP_BALL = 16
    OFFSIDE_L = 17
    OFFSIDE_R = 18
    PK_L = 19
    PK_R = 20
    FIRST_HALF_OVER = 21
    PAUSE = 22
    HUMAN = 23
    FOUL_CHARGE_L = 24
    FOUL_CHARGE_R = 25
    FOUL_PUSH_L = 26
    FOUL_PUSH_R = 27
    FOUL_MULTIPLE_ATTACKER_L = 28
    FOUL_MULTIPLE_ATTACKER_R = 29
    FOUL_BALL_OUT_L = 30
    FOUL_BALL_OUT_R = 31
    BACK_PASS_L = 32
    BACK_PASS_R = 33
    FREE_KICK_FAULT_L = 34
    FREE_KICK_FAULT_R = 35
    CATCH_FAULT_L = 36
    CATCH_FAULT_R = 37
    INDIRECT_FREE_KICK_L = 38
    INDIRECT_FREE_KICK_R = 39
    PENALTY_SETUP_L = 40  # the penalty shoot-out's modes (PenaltyRef, not built: docs/MATCHES.md)
    PENALTY_SETUP_R = 41
    PENALTY_READY_L = 42
    PENALTY_READY_R = 43
    PENALTY_TAKEN_L = 44
    PENALTY_TAKEN_R = 45
    PENALTY_MISS_L = 46
    PENALTY_MISS_R = 47
    PENALTY_SCORE_L = 48
    PENALTY_SCORE_R = 49

    @property
    def log_name(self) -> str:
        """The name rcssserver's logs and referee messages use (``PLAYMODE_STRINGS``)."""
        return MODE_NAMES[self]

    @classmethod
    def from_log(cls, name: str) -> PlayMode:
        try:
            return cls(MODE_NAMES.index(name))
        except ValueError:
            raise ValueError(f"unknown play mode {name!r}") from None


#: ``PLAYMODE_STRINGS`` of rcssserver ``src/types.h``, by ``PlayMode`` number
MODE_NAMES = (
    "",
    "before_kick_off",
    "time_over",
    "play_on",
    "kick_off_l",
    "kick_off_r",
    "kick_in_l",
    "kick_in_r",
    "free_kick_l",
    "free_kick_r",
    "corner_kick_l",
    "corner_kick_r",
    "goal_kick_l",
    "goal_kick_r",
    "goal_l",
    "goal_r",
    "drop_ball",
    "offside_l",
    "offside_r",
    "penalty_kick_l",
    "penalty_kick_r",
    "first_half_over",
    "pause",
    "human_judge",
    "foul_charge_l",
    "foul_charge_r",
    "foul_push_l",
    "foul_push_r",
    "foul_multiple_attack_l",
    "foul_multiple_attack_r",
    "foul_ballout_l",
    "foul_ballout_r",
    "back_pass_l",
    "back_pass_r",
    "free_kick_fault_l",
    "free_kick_fault_r",
    "catch_fault_l",
    "catch_fault_r",
    "indirect_free_kick_l",
    "indirect_free_kick_r",
    "penalty_setup_l",
    "penalty_setup_r",
    "penalty_ready_l",
    "penalty_ready_r",
    "penalty_taken_l",
    "penalty_taken_r",
    "penalty_miss_l",
    "penalty_miss_r",
    "penalty_score_l",
    "penalty_score_r",
)

LEFT, NEUTRAL, RIGHT = 1, 0, -1  #: rcssserver's ``Side`` values: x * side points to the side's attack
M = PlayMode

#: the modes in which the game stands still for a while after a call and the time does not run
#: (``Stadium::step``); a kick in them fails (``Player::kick``)
STOPPED = frozenset(
    {
        M.AFTER_GOAL_L,
        M.AFTER_GOAL_R,
        M.OFFSIDE_L,
        M.OFFSIDE_R,
        M.FOUL_CHARGE_L,
        M.FOUL_CHARGE_R,
        M.FOUL_PUSH_L,
        M.FOUL_PUSH_R,
        M.BACK_PASS_L,
        M.BACK_PASS_R,
        M.FREE_KICK_FAULT_L,
        M.FREE_KICK_FAULT_R,
        M.CATCH_FAULT_L,
        M.CATCH_FAULT_R,
    }
)
NO_KICK = STOPPED | {M.BEFORE_KICK_OFF, M.TIME_OVER}  #: ``Player::kick`` fails in these
#: ``FreeKickRef::freeKick``: the set plays a drop ball ends if nobody takes them in ``drop_ball_time``
FREE_KICKS = frozenset(
    {
        M.KICK_OFF_L,
        M.KICK_OFF_R,
        M.KICK_IN_L,
        M.KICK_IN_R,
        M.FREE_KICK_L,
        M.FREE_KICK_R,
        M.CORNER_KICK_L,
        M.CORNER_KICK_R,
        M.INDIRECT_FREE_KICK_L,
        M.INDIRECT_FREE_KICK_R,
    }
)
GOAL_KICKS = frozenset({M.GOAL_KICK_L, M.GOAL_KICK_R})
#: ``Stadium::changePlayMode``: the side that takes each set play (``kick_off_side``)
TAKER = {mode: LEFT for mode in FREE_KICKS | GOAL_KICKS if mode.name.endswith("_L")} | {
    mode: RIGHT for mode in FREE_KICKS | GOAL_KICKS if mode.name.endswith("_R")
}
_INDIRECT = frozenset(
    {
        M.BACK_PASS_L,
        M.BACK_PASS_R,
        M.FOUL_CHARGE_L,
        M.FOUL_CHARGE_R,
        M.FOUL_PUSH_L,
        M.FOUL_PUSH_R,
        M.INDIRECT_FREE_KICK_L,
        M.INDIRECT_FREE_KICK_R,
    }
)

# the pitch's fixed lengths (rcssserver ``ServerParam`` constants, src/serverparam.cpp)
PITCH_LENGTH, PITCH_WIDTH, PITCH_MARGIN = 105.0, 68.0, 5.0
PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH = 16.5, 40.32
GOAL_AREA_LENGTH, GOAL_AREA_WIDTH = 5.5, 18.32
KICK_OFF_CLEAR_DISTANCE = 9.15  # CENTER_CIRCLE_R
CLEAR_PLAYER_TIME = 5  # referee.cpp: the last cycles of a stop in which the players are cleared from the ball
AFTER_GOAL_WAIT = 50  # TouchRef
AFTER_STOP_WAIT = 30  # OffsideRef, FreeKickRef (faults), CatchRef (back pass, catch fault)
# the hot paths' constants as plain values (an enum member looked up on its class costs more than a global)
_DASH, _TURN, _TACKLE, _KICK, _CATCH = (
    int(ActionType.DASH),
    int(ActionType.TURN),
    int(ActionType.TACKLE),
    int(ActionType.KICK),
    int(ActionType.CATCH),
)
_NOOP_ROW = (float(ActionType.NOOP), 0.0, 0.0)
_PLAY_ON, _BEFORE_KICK_OFF, _TIME_OVER = M.PLAY_ON, M.BEFORE_KICK_OFF, M.TIME_OVER
_STILL = frozenset({M.BEFORE_KICK_OFF, M.TIME_OVER})
_FIELD_X, _FIELD_Y = PITCH_LENGTH / 2 + PITCH_MARGIN, PITCH_WIDTH / 2 + PITCH_MARGIN  # placePlayersInField's
_FOULS = frozenset({M.FOUL_CHARGE_L, M.FOUL_PUSH_L, M.FOUL_CHARGE_R, M.FOUL_PUSH_R})
_CATCH_STOPS = frozenset({M.BACK_PASS_L, M.BACK_PASS_R, M.CATCH_FAULT_L, M.CATCH_FAULT_R})
_NO_CATCH_FAULT = frozenset({M.AFTER_GOAL_L, M.AFTER_GOAL_R, M.TIME_OVER})
_AFTER_GOAL = frozenset({M.AFTER_GOAL_L, M.AFTER_GOAL_R})


@njit(cache=True)
def _all_within(position, x, y):
    """Every player (``position[1:]``) within ``|x|`` and ``|y|`` (False for a NaN, as numpy's ``<=``)."""
    for i in range(1, position.shape[0]):
        if not (abs(position[i, 0]) <= x and abs(position[i, 1]) <= y):
            return False
    return True


@dataclass(frozen=True)
class MatchRules:
    """The rules of a match, with rcssserver's parameter names and defaults (``src/serverparam.cpp``);
    times in cycles."""

    half_time: int = ranged(3000, ">= 1")  #: cycles per half (rcssserver's 300 s at 100 ms)
    nr_normal_halfs: int = ranged(2, ">= 1")
    extra_half_time: int = ranged(1000, ">= 0")
    nr_extra_halfs: int = ranged(2, ">= 0")  #: played when the normal halves end in a draw
    golden_goal: bool = False  #: a goal in extra time ends the match
    use_offside: bool = True
    kick_off_offside: bool = True  #: ``forbid_kick_off_offside``: players stay in their half for a kick-off
    free_kick_faults: bool = True
    back_passes: bool = True
    proper_goal_kicks: bool = False
    drop_ball_time: int = ranged(100, ">= 0")  #: 0: never
    ball_stuck_area: float = ranged(3.0, ">= 0")
    max_goal_kicks: int = ranged(3, ">= 0")
    stopped_ball_vel: float = ranged(0.01, ">= 0")
    goalie_max_moves: int = ranged(2, ">= -1")  #: -1: unlimited
    offside_active_area_size: float = ranged(2.5, ">= 0")
    offside_kick_margin: float = ranged(9.15, ">= 0")
    corner_kick_margin: float = ranged(1.0, ">= 0")
    kick_off_wait: int = ranged(100, ">= 0")  #: cycles before a kick-off (auto mode's ``kick_off_wait``)
    foul_detect_probability: float = ranged(0.5, "[0, 1]")

    def __post_init__(self):
        problems = check_ranges(self)
        if problems:
            raise ConfigError("[match] " + "; ".join(problems))

    @property
    def normal_time(self) -> int:
        return self.half_time * self.nr_normal_halfs

    @property
    def maximum_time(self) -> int:
        return self.normal_time + self.extra_half_time * self.nr_extra_halfs


# -- geometry helpers (rcssserver src/object.h RArea, CArea) -----------------------------------------------
def _in_rect(p, left, right, top, bottom) -> bool:
    return left <= p[0] <= right and top <= p[1] <= bottom


def _rect(center, size):
    (cx, cy), (sx, sy) = center, size
    return cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2


def _nearest_v_edge(p, left, right, top, bottom):
    x = left if abs(p[0] - left) < abs(p[0] - right) else right
    return np.array([x, min(max(p[1], top), bottom)])


def _nearest_rect_edge(p, left, right, top, bottom):
    if min(abs(p[0] - left), abs(p[0] - right)) < min(abs(p[1] - top), abs(p[1] - bottom)):
        return _nearest_v_edge(p, left, right, top, bottom)
    y = top if abs(p[1] - top) < abs(p[1] - bottom) else bottom
    return np.array([min(max(p[0], left), right), y])


def _nearest_circle_edge(p, center, radius):
    dif = np.asarray(p, dtype=np.float64) - center
    if dif[0] == 0.0 and dif[1] == 0.0:
        dif = np.array([EPS, EPS])
    return center + dif * (radius / math.hypot(dif[0], dif[1]))


def _rotate_about(p, center):
    """``p`` turned by 180 degrees about ``center``."""
    return 2.0 * np.asarray(center) - p


def truncate_to_pitch(pos) -> np.ndarray:
    """``Referee::truncateToPitch``."""
    x, y = PITCH_LENGTH / 2, PITCH_WIDTH / 2
    return np.array([min(max(pos[0], -x), x), min(max(pos[1], -y), y)])


def move_out_of_penalty(side: int, pos) -> np.ndarray:
    """``Referee::moveOutOfPenalty``: out of the penalty area of ``side`` (both for NEUTRAL)."""
    pos = np.array(pos, dtype=np.float64)
    for defending in (LEFT, RIGHT):
        if side == -defending:
            continue
        inside = (
            pos[0] <= -PITCH_LENGTH / 2 + PENALTY_AREA_LENGTH
            if defending == LEFT
            else pos[0] >= PITCH_LENGTH / 2 - PENALTY_AREA_LENGTH
        )
        if inside and abs(pos[1]) <= PENALTY_AREA_WIDTH / 2:
            pos[0] = -defending * (PITCH_LENGTH / 2 - PENALTY_AREA_LENGTH - EPS)
            pos[1] = PENALTY_AREA_WIDTH / 2 + EPS if pos[1] > 0 else -PENALTY_AREA_WIDTH / 2 - EPS
    return pos


def move_out_of_goal_area(side: int, pos) -> np.ndarray:
    """``Referee::moveOutOfGoalArea``."""
    pos = np.array(pos, dtype=np.float64)
    for defending in (LEFT, RIGHT):
        if side == -defending:
            continue
        inside = (
            pos[0] <= -PITCH_LENGTH / 2 + GOAL_AREA_LENGTH
            if defending == LEFT
            else pos[0] >= PITCH_LENGTH / 2 - GOAL_AREA_LENGTH
        )
        if inside and abs(pos[1]) <= GOAL_AREA_WIDTH / 2:
            pos[0] = -defending * (PITCH_LENGTH / 2 - GOAL_AREA_LENGTH - EPS)
    return pos


def in_penalty_area(side: int, pos, ball_size: float) -> bool:
    """``Referee::inPenaltyArea``: the ball at least partly inside ``side``'s penalty area (either
    for NEUTRAL)."""
    for defending in (LEFT, RIGHT):
        if side == -defending:
            continue
        centre = (-defending * (PITCH_LENGTH / 2 - PENALTY_AREA_LENGTH / 2), 0.0)
        size = (PENALTY_AREA_LENGTH + 2 * ball_size, PENALTY_AREA_WIDTH + 2 * ball_size)
        if _in_rect(pos, *_rect(centre, size)):
            return True
    return False


@dataclass
class Call:
    """One referee call: the play mode it set, when, and where the ball was put."""

    time: int
    stoppage: int
    mode: PlayMode
    ball: tuple[float, float]


class Match:
    """rcssserver's ``Stadium`` for a full match: the world, the play mode, the clock, the score and
    the referees that change them.

    ``step(commands)`` plays one cycle of server commands (``(n, 3)``, as ``World.step`` takes
    them) and ``move(seat, x, y)`` is the ``move`` command (before a kick-off and after a goal, and
    for a goalie holding the ball in a free kick). The referees hear of the cycle's kicks, tackles,
    catches and touches (``kick_taken``, ``ball_touched``, ...), then judge (``analyse``); a test can
    drive them alone, on states recorded from rcssserver (tests/test_match_referee.py)."""

    def __init__(
        self,
        left: int = 11,
        right: int = 11,
        rules: MatchRules | None = None,
        params: ServerParams | None = None,
        *,
        goalies: bool = True,
        seed: int = 0,
        deterministic: bool = False,
    ):
        if not (1 <= left <= 11 and 1 <= right <= 11):
            raise ConfigError(f"a team has 1 to 11 players, got {left} v {right}")
        self.rules = rules or MatchRules()
        self.params = params or ServerParams()
        self.counts = (left, right)
        n = left + right
        self.sides = np.array([LEFT] * left + [RIGHT] * right)
        self.unums = np.array(list(range(1, left + 1)) + list(range(1, right + 1)))
        self.goalie_flags = np.zeros(n, dtype=bool)
        if goalies:
            self.goalie_flags[[0, left]] = True
        self.world = World(self.params, n, tuple(self.goalie_flags))
        self.rng = np.random.default_rng(seed)
        self.deterministic = deterministic
        self.mode = PlayMode.BEFORE_KICK_OFF
        self.time = 0
        self.stoppage = 0
        self.score = [0, 0]  #: goals of the left and the right team
        self.kick_off_side = LEFT
        self.ball_catcher: int | None = None  #: the goalie holding the ball (``M_ball_catcher``)
        self.dash_count = np.zeros(n, dtype=np.int64)
        self.last_dash = np.full(n, -10, dtype=np.int64)  #: the clock at each player's last dash
        self.move_count = np.zeros(n, dtype=np.int64)
        self.goalie_moves = np.zeros(n, dtype=np.int64)  #: moves since its last catch
        self.calls: list[Call] = []
        self.messages: list[tuple[int, str]] = []  #: the referee's announcements (``sendRefereeAudio``)
        self._kick_off_wait = self.rules.kick_off_wait
        self.time_ref = TimeRef(self)
        self.referees = [
            self.time_ref,
            BallStuckRef(self),
            OffsideRef(self),
            FreeKickRef(self),
            TouchRef(self),
            CatchRef(self),
            FoulRef(self),
        ]
        self.place_initial()

    # -- state ------------------------------------------------------------------------------------
    @property
    def num_players(self) -> int:
        return self.world.num_players

    @property
    def ball(self) -> np.ndarray:
        return self.world.position[0]

    def player(self, seat: int) -> np.ndarray:
        return self.world.position[seat + 1]

    def side_of(self, seat: int) -> int:
        return int(self.sides[seat])

    def seats(self, side: int | None = None):
        return range(self.num_players) if side in (None, NEUTRAL) else np.flatnonzero(self.sides == side).tolist()

    def place_initial(self) -> None:
        """The players on their own half, spread across it, facing the other goal, the ball on the
        centre spot (before the teams ``move`` themselves into their formations)."""
        positions = np.zeros((self.num_players, 2))
        for side in (LEFT, RIGHT):
            seats = self.seats(side)
            for k, seat in enumerate(seats):
                positions[seat] = (-side * (10.0 + 35.0 * k / max(len(seats) - 1, 1)), 20.0 * ((k % 3) - 1))
        angles = np.where(self.sides == LEFT, 0.0, 180.0)
        self.world.set_state((0.0, 0.0), (0.0, 0.0), positions, angles)

    # -- commands of the stadium the referees use --------------------------------------------------
    def change_mode(self, mode: PlayMode) -> None:
        """``Stadium::changePlayMode``: every referee hears of it, then the set play's side."""
        self.mode = mode
        for referee in self.referees:
            referee.play_mode_change(mode)
        if mode in TAKER:
            self.kick_off_side = TAKER[mode]
        elif mode == M.DROP_BALL:
            self.kick_off_side = NEUTRAL
        self.calls.append(Call(self.time, self.stoppage, mode, (float(self.ball[0]), float(self.ball[1]))))
        if mode not in (M.AFTER_GOAL_L, M.AFTER_GOAL_R):
            self.announce(mode.log_name)

    def announce(self, message: str) -> None:
        self.messages.append((self.time, message))

    def place_ball(self, side: int, pos, mode: PlayMode | None = None) -> None:
        """``Stadium::placeBall``: the ball at rest at ``pos``, ``side`` to take it, then the mode."""
        self.world.position[0] = pos
        self.world.velocity[0] = 0.0
        self.world._accel[0] = 0.0
        self.kick_off_side = side
        if mode is not None:
            self.change_mode(mode)

    def clear_ball_catcher(self) -> None:
        self.ball_catcher = None

    def move_to(self, seat: int, pos) -> None:
        """``MPObject::moveTo``: a new position, the velocity kept."""
        self.world.position[seat + 1] = pos

    def place_player(self, seat: int, pos) -> None:
        """``Player::place``: a new position at rest."""
        self.world.position[seat + 1] = pos
        self.world.velocity[seat + 1] = 0.0

    def collisions(self) -> None:
        """``Stadium::collisions``; every player found on the ball touched it (``ballTouched``)."""
        for seat in self.world._resolve_collisions():
            if seat != self.ball_catcher:
                self.ball_touched(seat)

    def place_players_in_field(self) -> None:
        """``Stadium::placePlayersInField``: nobody beyond the pitch's 5 m margin."""
        if _all_within(self.world.position, _FIELD_X, _FIELD_Y):
            return
        left, right, top, bottom = -_FIELD_X, _FIELD_X, -_FIELD_Y, _FIELD_Y
        for seat in range(self.num_players):
            p = self.player(seat)
            if not _in_rect(p, left, right, top, bottom):
                self.move_to(seat, _nearest_rect_edge(p, left, right, top, bottom))

    def score_goal(self, side: int) -> None:
        self.score[0 if side == LEFT else 1] += 1

    # -- events the world reports, passed to every referee ----------------------------------------
    def kick_taken(self, seat: int) -> None:
        self.ball_catcher = None
        for referee in self.referees:
            referee.kick_taken(seat)

    def failed_kick_taken(self, seat: int) -> None:
        for referee in self.referees:
            referee.failed_kick_taken(seat)

    def tackle_taken(self, seat: int, foul: bool = False) -> None:
        self.ball_catcher = None
        for referee in self.referees:
            if isinstance(referee, FoulRef):
                referee.tackle_taken(seat, foul)
            else:
                referee.tackle_taken(seat)

    def dashed(self, seat: int) -> bool:
        """``Player::dashed``: a dash this cycle or the last."""
        return self.time - self.last_dash[seat] <= 1

    def failed_tackle_taken(self, seat: int) -> None:
        for referee in self.referees:
            referee.failed_kick_taken(seat)

    def ball_touched(self, seat: int) -> None:
        for referee in self.referees:
            referee.ball_touched(seat)

    def ball_caught(self, seat: int) -> None:
        """``Stadium::ballCaught``: overlaps resolved, the catch is a touch, the catch ref decides;
        in the free kick it gives, the goalie holds the ball."""
        self.announce(f"goalie_catch_ball_{'l' if self.side_of(seat) == LEFT else 'r'}")
        self.collisions()
        self.ball_touched(seat)
        for referee in self.referees:
            referee.ball_caught(seat)
        if self.mode in (M.FREE_KICK_L, M.FREE_KICK_R):
            self.ball_catcher = seat
            self.goalie_moves[seat] = 0

    def analyse(self) -> None:
        for referee in self.referees:
            referee.analyse()

    # -- the player's move command -----------------------------------------------------------------
    def move(self, seat: int, x: float, y: float) -> bool:
        """``Player::move``: ``(x, y)`` in the seat's team frame (its own goal at ``x = -52.5``),
        allowed before a kick-off and after a goal, and for the goalie holding the ball in its free
        kick (``goalie_max_moves`` times); ``False`` when the server ignores it."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        side = self.side_of(seat)
        if self.mode in (M.BEFORE_KICK_OFF, M.AFTER_GOAL_L, M.AFTER_GOAL_R):
            self.move_to(seat, (x * side, y * side))
            self.collisions()
        elif self.mode in (M.FREE_KICK_L, M.FREE_KICK_R) and self.ball_catcher == seat:
            limit = self.rules.goalie_max_moves
            if 0 <= limit <= self.goalie_moves[seat]:
                return False
            self.move_to(seat, (x * side, y * side))
            self.goalie_moves[seat] += 1
        else:
            return False
        self.move_count[seat] += 1
        return True

    # -- one cycle ---------------------------------------------------------------------------------
    def step(self, commands: np.ndarray) -> None:
        """``Stadium::step`` then ``checkAutoMode``: the commands take effect (a kick fails in the
        stopped modes, a catch outside play on), the world moves as the mode allows, the clock runs
        or stops, the referees judge, and an auto-mode kick-off follows ``kick_off_wait`` cycles
        before a kick-off."""
        world, mode = self.world, self.mode
        commands = np.array(commands, dtype=np.float64)
        # the command types as ints and plain lists: numpy's per-call cost on 22 rows, and on an
        # enum member, is more than the work (the same tests as whole-array masks, seat by seat)
        kinds = commands[:, 0].astype(np.int64).tolist()
        present = set(kinds)
        if mode in NO_KICK and (_KICK in present or _TACKLE in present):  # Player::kick fails, Player::tackle
            for seat, kind in enumerate(kinds):  # leaves the ball alone
                if kind == _KICK or kind == _TACKLE:
                    commands[seat] = _NOOP_ROW
        if mode != _PLAY_ON and _CATCH in present:
            for seat, kind in enumerate(kinds):
                if kind == _CATCH:
                    commands[seat] = _NOOP_ROW
        if mode in _STILL:  # nothing moves: only turns take effect
            commands[np.array(kinds) != _TURN] = _NOOP_ROW
        draws = world.draws(None if self.deterministic else self.rng)
        active = (world.frozen == 0).tolist()
        world.caught_by = -1  # the held ball is this class's (ball_catcher), not the world's
        world.actuate(commands, draws, not self.deterministic)
        executed = commands[:, 0].tolist()
        dashing = [
            seat for seat, kind in enumerate(kinds) if kind == _DASH and active[seat] and executed[seat] == _DASH
        ]
        if dashing:
            self.dash_count[dashing] += 1
            self.last_dash[dashing] = self.time
        touched = set(world.kicked_by)
        caught = world.caught_by
        world.caught_by = -1
        for seat in world.kicked_by:
            if seat == caught:
                continue
            if kinds[seat] == _TACKLE:
                self.tackle_taken(seat)
            else:
                self.kick_taken(seat)
        if _KICK in present or _TACKLE in present:
            for seat, kind in enumerate(kinds):
                if kind == _KICK and active[seat] and executed[seat] == _KICK and seat not in touched:
                    self.failed_kick_taken(seat)
            for seat, kind in enumerate(kinds):
                if kind == _TACKLE and active[seat] and seat not in touched:
                    self.failed_tackle_taken(seat)
        if caught >= 0:
            self.ball_caught(caught)
        noisy = not self.deterministic
        if self.mode == _BEFORE_KICK_OFF:
            world.advance(draws, noisy, move=False)
            self.stoppage += 1
            self.analyse()
        elif self.mode in STOPPED:
            before = self.mode
            self.clear_ball_catcher()
            self._move_objects(draws, noisy)
            self.stoppage += 1
            self.analyse()
            if self.mode != before:
                self.time += 1
                self.stoppage = 0
        elif self.mode != _TIME_OVER:
            self._move_objects(draws, noisy)
            self.time += 1
            self.stoppage = 0
            self.analyse()
        else:
            world.advance(draws, noisy, move=False)
            self.stoppage += 1
        self._auto_kick_off()

    def _move_objects(self, draws, noisy) -> None:
        """``Stadium::incMovableObjects``: movement, overlaps (each a touch of the ball), and the held
        ball kept in front of its goalie."""
        self.world.advance(draws, noisy)
        for seat in self.world.collided_with_ball:
            if seat != self.ball_catcher:
                self.ball_touched(seat)
        if self.ball_catcher is not None:
            seat = self.ball_catcher
            reach = self.params.player_size + self.params.ball_size
            angle = math.radians(self.world.body_angle[seat])
            self.world.position[0] = self.player(seat) + reach * np.array([math.cos(angle), math.sin(angle)])
            self.world.velocity[0] = 0.0

    def _auto_kick_off(self) -> None:
        """``Stadium::checkAutoMode``: before a kick-off with time left, kick off after
        ``kick_off_wait`` cycles."""
        if self.mode == _BEFORE_KICK_OFF and self.time < self.rules.maximum_time:
            if self._kick_off_wait > 0:
                self._kick_off_wait -= 1
            if self._kick_off_wait <= 0:
                self.kick_off()
        else:
            self._kick_off_wait = self.rules.kick_off_wait

    def kick_off(self) -> None:
        """``Stadium::kickOff``: at the start of a half, the side whose turn it is kicks off from
        the centre (stamina recovered in normal time)."""
        rules, time = self.rules, self.time
        normal = rules.normal_time
        at_half = (time <= normal and time % rules.half_time == 0) or (
            time > normal and rules.extra_half_time > 0 and (time - normal) % rules.extra_half_time == 0
        )
        if not at_half:
            return
        current, half = (time - normal, rules.extra_half_time) if time > normal else (time, rules.half_time)
        if time < normal:
            self.world.stamina[:] = self.params.stamina_max
            self.world.effort[:] = 1.0
            self.world.recovery[:] = 1.0
        side = LEFT if half <= 0 or (current // half) % 2 == 0 else RIGHT
        self.place_ball(side, (0.0, 0.0), M.KICK_OFF_L if side == LEFT else M.KICK_OFF_R)

    def call_half_time(self, kick_off_side: int, count: int) -> None:
        """``Stadium::callHalfTime``: before the kick-off of half ``count + 1``, the clock set to its
        start."""
        self.ball_catcher = None
        self.place_ball(kick_off_side, (0.0, 0.0), M.BEFORE_KICK_OFF)
        rules = self.rules
        if count < rules.nr_normal_halfs:
            self.time = rules.half_time * count
        else:
            self.time = rules.normal_time + rules.extra_half_time * (count - rules.nr_normal_halfs)

    @property
    def over(self) -> bool:
        return self.mode == M.TIME_OVER


class Referee:
    """One of rcssserver's referees (``Referee``): hooks that do nothing unless overridden, and the
    helpers they share."""

    def __init__(self, match: Match):
        self.match = match

    def kick_taken(self, seat: int) -> None: ...

    def failed_kick_taken(self, seat: int) -> None: ...

    def tackle_taken(self, seat: int) -> None:
        self.kick_taken(seat)  # rcssserver's referees but the foul ref treat a tackle as a kick

    def ball_touched(self, seat: int) -> None: ...

    def ball_caught(self, seat: int) -> None: ...

    def play_mode_change(self, mode: PlayMode) -> None: ...

    def analyse(self) -> None: ...

    # -- the awards (Referee::award*) -----------------------------------------------------------------
    def award_free_kick(self, side: int, pos) -> None:
        pos = move_out_of_penalty(-side, truncate_to_pitch(pos))
        self.match.place_ball(side, pos, M.FREE_KICK_L if side == LEFT else M.FREE_KICK_R)

    def award_goal_kick(self, side: int, pos) -> None:
        y = GOAL_AREA_WIDTH / 2 if pos[1] > 0 else -GOAL_AREA_WIDTH / 2
        x = -side * (PITCH_LENGTH / 2 - GOAL_AREA_LENGTH)
        self.match.clear_ball_catcher()
        self.match.place_ball(side, (x, y), M.GOAL_KICK_L if side == LEFT else M.GOAL_KICK_R)

    def award_drop_ball(self, pos) -> None:
        match = self.match
        match.clear_ball_catcher()
        pos = move_out_of_penalty(NEUTRAL, truncate_to_pitch(pos))
        match.place_ball(NEUTRAL, pos, M.DROP_BALL)
        match.place_players_in_field()
        match.change_mode(M.PLAY_ON)

    def award_kick_in(self, side: int, pos) -> None:
        self.match.clear_ball_catcher()
        self.match.place_ball(side, truncate_to_pitch(pos), M.KICK_IN_L if side == LEFT else M.KICK_IN_R)

    def award_corner_kick(self, side: int, pos) -> None:
        margin = self.match.rules.corner_kick_margin
        y = PITCH_WIDTH / 2 - margin if pos[1] > 0 else -PITCH_WIDTH / 2 + margin
        x = side * (PITCH_LENGTH / 2 - margin)
        self.match.clear_ball_catcher()
        self.match.place_ball(side, (x, y), M.CORNER_KICK_L if side == LEFT else M.CORNER_KICK_R)

    # -- moving players (Referee::placePlayersInTheirField, clearPlayersFromBall) -----------------------
    def place_players_in_their_field(self) -> None:
        """``Referee::placePlayersInTheirField``: each player back in its own half (for a kick-off
        with ``kick_off_offside``: just behind the halfway line; otherwise anywhere in the half, at
        random), and the side not kicking off out of the centre circle."""
        match = self.match
        kick_off_offside = match.rules.kick_off_offside and match.mode in (M.KICK_OFF_L, M.KICK_OFF_R)
        size = match.params.player_size
        half = (PITCH_LENGTH / 2, PITCH_WIDTH)
        for seat in range(match.num_players):
            side, p = match.side_of(seat), match.player(seat)
            if side * p[0] > 0:  # in the other team's half
                if kick_off_offside:
                    match.move_to(seat, (-side * size, p[1]))
                else:
                    left, right, top, bottom = _rect((-side * PITCH_LENGTH / 4, 0.0), half)
                    match.move_to(seat, (match.rng.uniform(left, right), match.rng.uniform(top, bottom)))
            if side != match.kick_off_side:
                radius = KICK_OFF_CLEAR_DISTANCE + size
                p = match.player(seat)
                if math.hypot(p[0], p[1]) <= radius:
                    match.move_to(seat, _nearest_circle_edge(p, np.zeros(2), radius))

    def clear_players_from_ball(self, side: int) -> None:
        """``Referee::clearPlayersFromBall``: the players of ``side`` (everyone for NEUTRAL) put on
        the edge of the circle the set play keeps clear around the ball: 9.15 m, or the goal area's
        length for a back pass or a foul in the penalty area; for an indirect free kick a defender
        may stay on its goal line. Up to ten rounds, the overlaps resolved after each."""
        match = self.match
        ball = match.ball.copy()
        mode = match.mode
        size = match.params.player_size
        ball_size = match.params.ball_size
        near_box = (mode in (M.FOUL_CHARGE_L, M.FOUL_PUSH_L) and in_penalty_area(LEFT, ball, ball_size)) or (
            mode in (M.FOUL_CHARGE_R, M.FOUL_PUSH_R) and in_penalty_area(RIGHT, ball, ball_size)
        )
        clear = GOAL_AREA_LENGTH if mode in (M.BACK_PASS_L, M.BACK_PASS_R) or near_box else KICK_OFF_CLEAR_DISTANCE
        indirect = mode in _INDIRECT
        max_x, max_y = PITCH_LENGTH / 2 + PITCH_MARGIN, PITCH_WIDTH / 2 + PITCH_MARGIN
        at_corner = abs(ball[0]) > max_x - clear and abs(ball[1]) > max_y - clear
        for _ in range(10):
            moved = False
            for seat in match.seats(side):
                p = match.player(seat).copy()
                if indirect and abs(p[0]) >= PITCH_LENGTH / 2:
                    continue  # a defender may stand on the goal line
                radius = clear + size
                if math.hypot(*(p - ball)) > radius:
                    continue
                new = _nearest_circle_edge(p, ball, radius + 1.0e-5)
                if at_corner and abs(new[0]) > PITCH_LENGTH / 2 and abs(new[1]) > PITCH_WIDTH / 2:
                    new = _rotate_about(new, ball)
                if indirect and abs(new[0]) > PITCH_LENGTH / 2:
                    tangent = (new[1] - ball[1]) / (new[0] - ball[0])
                    new[0] = math.copysign(PITCH_LENGTH / 2, new[0])
                    new[1] = ball[1] + tangent * (new[0] - ball[0])
                if abs(new[0]) > max_x:
                    theta = math.acos((max_x - abs(ball[0])) / radius)
                    dy = abs(radius * math.sin(theta))
                    new[0] = -max_x if new[0] < 0 else max_x
                    new[1] = ball[1] + (-dy - 1.0e-5 if new[1] < ball[1] else dy + 1.0e-5)
                if abs(new[1]) > max_y:
                    theta = math.acos((max_y - abs(ball[1])) / radius)
                    dx = abs(radius * math.sin(theta))
                    new[0] = ball[0] + (-dx - 1.0e-5 if new[0] < ball[0] else dx + 1.0e-5)
                    new[1] = -max_y if new[1] < 0 else max_y
                if abs(new[0]) > max_x or abs(new[1]) > max_y:
                    new = _rotate_about(new, ball)
                match.place_player(seat, new)
                moved = True
            if not moved:
                break
            match.collisions()


class TimeRef(Referee):
    """``TimeRef``: the halves, extra time when the normal halves end in a draw, and time over. The
    clock stands in the stopped modes."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.half_time_count = 0

    def analyse(self) -> None:
        match, rules = self.match, self.match.rules
        if match.mode in STOPPED or match.mode in _STILL:
            return
        time, normal = match.time, rules.normal_time
        if time >= rules.maximum_time:
            match.announce("time_up")
            match.change_mode(M.TIME_OVER)
        elif time >= normal:
            extra_count = self.half_time_count + 1 - rules.nr_normal_halfs
            drawn = match.score[0] == match.score[1]
            if rules.golden_goal and not drawn:
                match.announce("time_up")
                match.change_mode(M.TIME_OVER)
            elif time >= normal + rules.extra_half_time * extra_count:
                if extra_count == 0 and not drawn:
                    match.announce("time_up")
                    match.change_mode(M.TIME_OVER)
                else:
                    self._half_time("time_extended")
        elif time >= rules.half_time * (self.half_time_count + 1):
            self._half_time("half_time")

    def _half_time(self, message: str) -> None:
        self.half_time_count += 1
        kick_off_side = LEFT if self.half_time_count % 2 == 0 else RIGHT
        self.match.announce(message)
        self.match.call_half_time(kick_off_side, self.half_time_count)
        self.place_players_in_their_field()


class BallStuckRef(Referee):
    """``BallStuckRef``: a drop ball where the ball is, when in play on it stays within
    ``ball_stuck_area`` of one point for ``drop_ball_time`` cycles."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.last_ball = np.zeros(2)
        self.counter = 0

    def analyse(self) -> None:
        match, rules = self.match, self.match.rules
        if rules.ball_stuck_area <= 0.0 or rules.drop_ball_time <= 0:
            return
        ball = match.ball.copy()
        if match.mode != _PLAY_ON:
            self.last_ball, self.counter = ball, 0
            return
        (x, y), (last_x, last_y) = ball.tolist(), self.last_ball.tolist()
        dx, dy = x - last_x, y - last_y  # numpy's sum of the squares, on floats
        if dx * dx + dy * dy <= rules.ball_stuck_area**2:
            self.counter += 1
            if self.counter >= rules.drop_ball_time:
                self.last_ball, self.counter = ball, 0
                self.award_drop_ball(ball)
        else:
            self.last_ball, self.counter = ball, 0


@dataclass
class _Candidate:
    seat: int
    line: float  #: the offside line when the ball was played
    y: float


class OffsideRef(Referee):
    """``OffsideRef``: when a player plays the ball, the teammates beyond the offside line (the
    second-last opponent or the ball, whichever is further) are marked; a marked player who then
    plays the ball (or fails a kick within ``offside_active_area_size`` of it) is offside. The free
    kick is given where it stood on the line; no marks from goal kicks, kick-ins and corners."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.candidates: list[_Candidate] = []
        self.last_kick: tuple[int, int] | None = None
        self.last_kicker_side = NEUTRAL
        self.offside_pos = np.zeros(2)
        self.after_offside_time = 0

    def kick_taken(self, seat: int) -> None:
        self._set_offside_mark(seat)

    def ball_touched(self, seat: int) -> None:
        self._set_offside_mark(seat)

    def failed_kick_taken(self, seat: int) -> None:
        """``checkIntentionalAction``: a marked player that tries to play the ball near it."""
        match = self.match
        if not match.rules.use_offside:
            return
        reach = match.rules.offside_active_area_size
        for candidate in list(self.candidates):
            if candidate.seat == seat and float(np.sum((match.player(seat) - match.ball) ** 2)) < reach**2:
                self.offside_pos = np.array([candidate.line, candidate.y])
                self._call_offside()

    def analyse(self) -> None:
        match = self.match
        if not match.rules.use_offside:
            return
        mode = match.mode
        if mode == _PLAY_ON:
            return  # nothing to count down, and the marks stand
        if mode in (M.BEFORE_KICK_OFF, M.KICK_OFF_L, M.KICK_OFF_R):
            if match.rules.kick_off_offside:
                self.place_players_in_their_field()
            return
        for offside, free_kick, side in ((M.OFFSIDE_L, M.FREE_KICK_R, LEFT), (M.OFFSIDE_R, M.FREE_KICK_L, RIGHT)):
            if mode == offside:
                self.after_offside_time += 1
                if self.after_offside_time > AFTER_STOP_WAIT - CLEAR_PLAYER_TIME:
                    self.clear_players_from_ball(side)
                self._check_player_after_offside()
                if self.after_offside_time > AFTER_STOP_WAIT:
                    match.change_mode(free_kick)
                return
        if mode != M.PLAY_ON:
            self.candidates.clear()

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode in (M.OFFSIDE_L, M.OFFSIDE_R):
            self.after_offside_time = 0  # as callOffside does right after the call
        if mode != M.PLAY_ON:
            self.candidates.clear()

    def _set_offside_mark(self, kicker: int) -> None:
        match = self.match
        if not match.rules.use_offside:
            return
        now = (match.time, match.stoppage)
        if self.last_kick == now:  # two players played the ball in one cycle: nobody is marked
            self.last_kicker_side = NEUTRAL
            self.candidates.clear()
            return
        self.last_kick = now
        side = match.side_of(kicker)
        self.last_kicker_side = side
        for candidate in self.candidates:
            if candidate.seat == kicker:
                self.offside_pos = np.array([candidate.line, candidate.y])
                self._call_offside()
                return
        self.candidates.clear()
        if match.mode in (M.GOAL_KICK_L, M.GOAL_KICK_R, M.KICK_IN_L, M.KICK_IN_R, M.CORNER_KICK_L, M.CORNER_KICK_R):
            return
        # the second-last opponent's x (in the kicker's attacking direction), from 0 (the halfway line)
        first = second = 0.0
        for seat in match.seats(-side):
            x = side * match.player(seat)[0]
            if x > second:
                second = x
                if second > first:
                    first, second = second, first
        ball_x = side * match.ball[0]
        line = max(second, ball_x)
        for seat in match.seats(side):
            p = match.player(seat)
            if side * p[0] > line and seat != kicker:
                self.candidates.append(_Candidate(seat, side * line, float(p[1])))

    def _call_offside(self) -> None:
        match = self.match
        if self.last_kicker_side == NEUTRAL:
            return
        margin = match.rules.corner_kick_margin
        pt = _rect((0.0, 0.0), (PITCH_LENGTH - 2 * margin, PITCH_WIDTH - 2 * margin))
        g_l = _rect((-PITCH_LENGTH / 2 + GOAL_AREA_LENGTH / 2, 0.0), (GOAL_AREA_LENGTH, GOAL_AREA_WIDTH))
        g_r = _rect((PITCH_LENGTH / 2 - GOAL_AREA_LENGTH / 2, 0.0), (GOAL_AREA_LENGTH, GOAL_AREA_WIDTH))
        at = self.offside_pos
        y_sign = 1.0 if at[1] > 0 else -1.0
        if at[0] > PITCH_LENGTH / 2 or _in_rect(at, *g_r):
            pos = np.array([PITCH_LENGTH / 2 - GOAL_AREA_LENGTH, y_sign * GOAL_AREA_WIDTH / 2])
        elif at[0] < -PITCH_LENGTH / 2 or _in_rect(at, *g_l):
            pos = np.array([-PITCH_LENGTH / 2 + GOAL_AREA_LENGTH, y_sign * GOAL_AREA_WIDTH / 2])
        elif not _in_rect(at, *pt):
            pos = _nearest_rect_edge(at, *pt)
        else:
            pos = at.copy()
        if self.last_kicker_side == LEFT:
            match.place_ball(RIGHT, pos, M.OFFSIDE_L)
        else:
            match.place_ball(LEFT, pos, M.OFFSIDE_R)
        match.clear_ball_catcher()
        self.candidates.clear()
        match.place_players_in_field()
        self.after_offside_time = 0

    def _check_player_after_offside(self) -> None:
        """``checkPlayerAfterOffside``: the offside team out of 2.5 m of the free kick's spot and
        back onside by ``offside_kick_margin``."""
        match = self.match
        at = self.offside_pos
        if match.mode == M.OFFSIDE_R:
            centre, size, side = (PITCH_LENGTH / 4 + at[0] / 2, 0.0), (PITCH_LENGTH / 2 - at[0], PITCH_WIDTH), RIGHT
        elif match.mode == M.OFFSIDE_L:
            centre, size, side = (-PITCH_LENGTH / 4 + at[0] / 2, 0.0), (PITCH_LENGTH / 2 + at[0], PITCH_WIDTH), LEFT
        else:
            return
        field = _rect(centre, size)
        margin = match.rules.offside_kick_margin
        for seat in match.seats(side):
            p = match.player(seat)
            if math.hypot(*(p - at)) <= 2.5:
                match.move_to(seat, _nearest_circle_edge(p, at, 2.5))
                p = match.player(seat)
            if not _in_rect(p, *field):
                edge = _nearest_v_edge(p, *field)
                edge[0] += margin if side == RIGHT else -margin
                match.move_to(seat, edge)


class FreeKickRef(Referee):
    """``FreeKickRef``: a set play becomes play on when the ball moves; opponents kept 9.15 m away;
    a taker who plays the ball again before anyone else, having dashed, commits a free-kick fault;
    goal kicks must leave the penalty area; a set play nobody takes in ``drop_ball_time`` becomes a
    drop ball."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.kick_taken_by: int | None = None
        self.taker_dashes = 0
        self.timer = -1
        self.goal_kick_count = 0
        self.after_fault_time = 0

    def kick_taken(self, seat: int) -> None:
        match = self.match
        mode = match.mode
        side = match.side_of(seat)
        if mode in GOAL_KICKS:
            if TAKER[mode] != side:  # an opponent played the ball in the penalty area
                self.award_goal_kick(-side, match.ball.copy())
                self.goal_kick_count = -1
                self.kick_taken_by = None
                return
            if self.kick_taken_by is not None:
                if seat != self.kick_taken_by:
                    if match.rules.proper_goal_kicks:
                        self.award_goal_kick(match.side_of(self.kick_taken_by), match.ball.copy())
                elif self.taker_dashes != match.dash_count[seat]:
                    if match.rules.free_kick_faults:
                        self._call_fault(side, match.ball.copy())
                    elif match.rules.proper_goal_kicks:
                        self.award_goal_kick(side, match.ball.copy())
            self._note_taker(seat)
        elif mode in (M.OFFSIDE_L, M.OFFSIDE_R):
            pass
        elif mode != M.PLAY_ON:
            self._note_taker(seat)
            match.change_mode(M.PLAY_ON)
        elif self.kick_taken_by is not None:
            if self.kick_taken_by == seat and match.rules.free_kick_faults:
                if match.dash_count[seat] > self.taker_dashes:
                    self._call_fault(side, match.ball.copy())
            else:
                self.kick_taken_by = None

    def ball_touched(self, seat: int) -> None:
        match = self.match
        side = match.side_of(seat)
        if match.mode in GOAL_KICKS and TAKER[match.mode] != side:
            self.award_goal_kick(-side, match.ball.copy())
            self.goal_kick_count = -1
            self.kick_taken_by = None
            return
        if self.kick_taken_by is not None:
            if self.kick_taken_by == seat and match.rules.free_kick_faults:
                if match.dash_count[seat] > self.taker_dashes:
                    self._call_fault(side, match.ball.copy())
            else:
                self.kick_taken_by = None

    def _note_taker(self, seat: int) -> None:
        self.kick_taken_by = seat
        self.taker_dashes = int(self.match.dash_count[seat])

    def analyse(self) -> None:
        match = self.match
        mode = match.mode
        if mode == _PLAY_ON:  # what the rest does in play on
            match.place_players_in_field()
            return
        for fault, free_kick, side in (
            (M.FREE_KICK_FAULT_L, M.FREE_KICK_R, LEFT),
            (M.FREE_KICK_FAULT_R, M.FREE_KICK_L, RIGHT),
        ):
            if mode == fault:
                self.after_fault_time += 1
                if self.after_fault_time > AFTER_STOP_WAIT - CLEAR_PLAYER_TIME:
                    self.clear_players_from_ball(side)
                if self.after_fault_time > AFTER_STOP_WAIT:
                    match.change_mode(free_kick)
                return
        if mode in (M.BACK_PASS_L, M.BACK_PASS_R, M.CATCH_FAULT_L, M.CATCH_FAULT_R):
            return  # the catch ref's
        if mode in GOAL_KICKS:
            self._place_players_for_goal_kick()
            match.place_players_in_field()
            ball_size = match.params.ball_size
            if not in_penalty_area(NEUTRAL, match.ball, ball_size):
                match.change_mode(M.PLAY_ON)
            elif self.kick_taken_by is not None and match.rules.proper_goal_kicks:
                if math.hypot(*match.world.velocity[0]) < match.rules.stopped_ball_vel:
                    taker_side = match.side_of(self.kick_taken_by)
                    if self.goal_kick_count >= match.rules.max_goal_kicks:
                        self.award_free_kick(-taker_side, match.ball.copy())
                    else:
                        self.award_goal_kick(taker_side, match.ball.copy())
            else:
                self._count_down()
            return
        if mode not in STOPPED and mode not in (M.PLAY_ON, M.BEFORE_KICK_OFF, M.TIME_OVER):
            if match.world.velocity[0, 0] != 0.0 or match.world.velocity[0, 1] != 0.0:
                match.change_mode(M.PLAY_ON)
        match.place_players_in_field()
        if mode not in STOPPED and mode not in (M.PLAY_ON, M.TIME_OVER, M.GOAL_KICK_L, M.GOAL_KICK_R):
            self.clear_players_from_ball(-match.kick_off_side)
        if mode in FREE_KICKS:
            self._count_down()

    def _count_down(self) -> None:
        if self.timer > -1:
            self.timer -= 1
        if self.timer == 0:
            self.award_drop_ball(self.match.ball.copy())

    def play_mode_change(self, mode: PlayMode) -> None:
        match = self.match
        if mode != M.PLAY_ON:
            self.kick_taken_by = None
        if mode in TAKER:
            self.clear_players_from_ball(-TAKER[mode])
        elif mode == M.DROP_BALL:
            self.clear_players_from_ball(NEUTRAL)
        if mode in GOAL_KICKS:
            self.timer = match.rules.drop_ball_time
            self.goal_kick_count = self.goal_kick_count + 1 if match.mode in GOAL_KICKS else 0
        else:
            self.goal_kick_count = 0
        if mode in FREE_KICKS:
            self.timer = match.rules.drop_ball_time
        if mode not in FREE_KICKS and mode not in GOAL_KICKS:
            self.timer = -1
        if mode in (M.FREE_KICK_FAULT_L, M.FREE_KICK_FAULT_R):
            match.clear_ball_catcher()
            self.after_fault_time = 0

    def _call_fault(self, side: int, pos) -> None:
        """``callFreeKickFault``: the other side's free kick (after the stop) where the ball is."""
        match = self.match
        pos = move_out_of_penalty(side, truncate_to_pitch(pos))
        match.clear_ball_catcher()
        match.place_ball(-side, pos, M.FREE_KICK_FAULT_L if side == LEFT else M.FREE_KICK_FAULT_R)
        self.after_fault_time = 0

    def _place_players_for_goal_kick(self) -> None:
        """``placePlayersForGoalkick``: the opponents out of the kicking team's penalty area."""
        match = self.match
        kicking = TAKER[match.mode]
        opponents = -kicking
        size = match.params.player_size
        left, right, top, bottom = _rect(
            (-kicking * (PITCH_LENGTH / 2 - PENALTY_AREA_LENGTH / 2), 0.0), (PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH)
        )
        area = (left - size, right + size, top - size, bottom + size)
        for seat in match.seats(opponents):
            p = match.player(seat)
            if _in_rect(p, *area):
                new = _nearest_rect_edge(p, *area)
                if new[0] * opponents >= PITCH_LENGTH / 2:
                    new[0] = (PITCH_LENGTH / 2 - PENALTY_AREA_LENGTH - size) * opponents
                match.move_to(seat, new)


class TouchRef(Referee):
    """``TouchRef``: goals (the ball across the goal line between the posts), and where the ball
    leaves the pitch, the restart by who touched it last: a kick-in, a corner kick or a goal kick.
    After a goal, 50 cycles, then the other side's kick-off."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.last_touched: int | None = None
        self.indirect_mode = False
        self.last_indirect_kicker: int | None = None
        self.after_goal_time = 0
        self.prev_ball = np.zeros(2)

    def kick_taken(self, seat: int) -> None:
        match = self.match
        if abs(match.ball[0]) > PITCH_LENGTH / 2 + match.params.ball_size:
            return
        if match.mode == M.PLAY_ON and self.last_indirect_kicker is not None and self.last_indirect_kicker != seat:
            self.last_indirect_kicker = None
            self.indirect_mode = False
        if self.indirect_mode:
            self.last_indirect_kicker = seat
        self.last_touched = seat

    ball_touched = kick_taken

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode in (M.AFTER_GOAL_L, M.AFTER_GOAL_R):
            self.after_goal_time = 0  # rcssserver zeroes it just before (checkGoal): the same count
        if mode != M.PLAY_ON:
            self.last_touched = None
        if mode in (M.INDIRECT_FREE_KICK_L, M.INDIRECT_FREE_KICK_R):
            self.last_indirect_kicker = None
            self.indirect_mode = True
        elif mode not in (M.PLAY_ON, M.DROP_BALL):
            self.last_indirect_kicker = None
            self.indirect_mode = False

    def analyse(self) -> None:
        self._analyse()
        self.prev_ball = self.match.ball.copy()

    def _analyse(self) -> None:
        match = self.match
        mode = match.mode
        x, y = match.world.position[0].tolist()
        ball_size = match.params.ball_size
        if mode not in _AFTER_GOAL and abs(x) <= PITCH_LENGTH / 2 + ball_size and abs(y) <= PITCH_WIDTH / 2 + ball_size:
            return  # the ball in the pitch: no goal, nothing out (what the rest finds then)
        for after_goal, kick_off, side in ((M.AFTER_GOAL_L, M.KICK_OFF_R, RIGHT), (M.AFTER_GOAL_R, M.KICK_OFF_L, LEFT)):
            if mode == after_goal:
                self.after_goal_time += 1
                if self.after_goal_time > AFTER_GOAL_WAIT:
                    match.place_ball(side, (0.0, 0.0), kick_off)
                    self.place_players_in_their_field()
                return
        if self._check_goal() or mode == M.TIME_OVER:
            return
        ball = match.ball.copy()
        out_x = PITCH_LENGTH / 2 + match.params.ball_size
        touched = NEUTRAL if self.last_touched is None else match.side_of(self.last_touched)
        if abs(ball[0]) > out_x:
            if ball[0] > out_x:
                if touched == RIGHT:
                    self.award_corner_kick(LEFT, ball)
                elif match.ball_catcher is None:
                    self.award_goal_kick(RIGHT, ball)
            elif ball[0] < PITCH_LENGTH / 2 - match.params.ball_size:
                if touched == LEFT:
                    self.award_corner_kick(RIGHT, ball)
                elif match.ball_catcher is None:
                    self.award_goal_kick(LEFT, ball)
        elif abs(ball[1]) > PITCH_WIDTH / 2 + match.params.ball_size:
            if touched == NEUTRAL:
                self.award_drop_ball(ball)
            else:
                self.award_kick_in(-touched, ball)

    def _check_goal(self) -> bool:
        """``TouchRef::checkGoal`` (not in indirect mode): the goal, the 50-cycle stop, or time
        over for a golden goal in extra time."""
        match = self.match
        if match.mode in (M.AFTER_GOAL_L, M.AFTER_GOAL_R, M.TIME_OVER) or self.indirect_mode:
            return False
        if abs(match.ball[0]) <= PITCH_LENGTH / 2 + match.params.ball_size:
            return False
        catcher = None if match.ball_catcher is None else match.side_of(match.ball_catcher)
        for defending, scorer, after in ((LEFT, RIGHT, M.AFTER_GOAL_R), (RIGHT, LEFT, M.AFTER_GOAL_L)):
            if catcher in (None, defending) and self._crossed_goal_line(defending):
                match.score_goal(scorer)
                match.announce(f"goal_{'l' if scorer == LEFT else 'r'}_{match.score[0 if scorer == LEFT else 1]}")
                self.after_goal_time = 0
                match.place_ball(defending, match.ball.copy())
                rules = match.rules
                if rules.golden_goal and match.time >= rules.normal_time:
                    match.change_mode(M.TIME_OVER)
                else:
                    match.change_mode(after)
                return True
        return False

    def _crossed_goal_line(self, side: int) -> bool:
        """``Referee::crossGoalLine`` for the goal ``side`` defends, from the last cycle's ball."""
        match = self.match
        (x0, y0), (x, y) = self.prev_ball, match.ball
        ball_size, line = match.params.ball_size, PITCH_LENGTH / 2 + match.params.ball_size
        mouth = match.params.goal_width / 2 + match.params.goal_post_radius
        if x0 == x or abs(x) <= line or abs(x0) > line or side * x >= 0:
            return False
        if abs(y0) > mouth and abs(x0) > PITCH_LENGTH / 2:
            return False
        gradient = (y - y0) / (x - x0)
        crossing = gradient * (line * -side) + (y0 - gradient * x0)
        del ball_size
        return abs(crossing) <= mouth


class CatchRef(Referee):
    """``CatchRef``: a catch outside the goalie's penalty area is a catch fault; a catch of the
    ball a teammate played to it (no opponent touching it since) is a back pass; otherwise the
    goalie's free kick."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.left_touched = self.right_touched = False
        self.last_passer: int | None = None
        self.before_last_passer: int | None = None
        self.last_pass_time = -1
        self.after_back_pass_time = 0
        self.after_catch_fault_time = 0

    def _touch(self, seat: int) -> bool:
        if self.match.side_of(seat) == LEFT:
            self.left_touched = True
        else:
            self.right_touched = True
        if self.left_touched and self.right_touched:
            self.last_passer = self.before_last_passer = None
            return True
        return False

    def kick_taken(self, seat: int) -> None:
        if self._touch(seat):
            return
        if self.last_passer != seat:
            self.before_last_passer = self.last_passer
            self.last_passer = seat
        self.last_pass_time = self.match.time

    def ball_touched(self, seat: int) -> None:
        self._touch(seat)

    def ball_caught(self, seat: int) -> None:
        match = self.match
        side = match.side_of(seat)
        playing = match.mode not in (M.AFTER_GOAL_L, M.AFTER_GOAL_R, M.TIME_OVER)
        if playing and not in_penalty_area(side, match.ball, match.params.ball_size):
            self._call_catch_fault(side, match.ball.copy())
            return
        passer, before = self.last_passer, self.before_last_passer
        if match.rules.back_passes and playing and passer is not None and match.side_of(passer) == side:
            own_after_opponent = passer == seat and before is not None and match.side_of(before) != side
            same_cycle = match.time == self.last_pass_time and (before is None or match.side_of(before) != side)
            if not (own_after_opponent or same_cycle):
                self._call_back_pass(side)
                return
        self.last_passer = self.before_last_passer = None
        self.award_free_kick(side, match.ball.copy())

    def analyse(self) -> None:
        match = self.match
        mode = match.mode
        self.left_touched = self.right_touched = False
        if mode in _CATCH_STOPS:
            for stop, free_kick, side, counter in (
                (M.BACK_PASS_L, M.INDIRECT_FREE_KICK_R, LEFT, "after_back_pass_time"),
                (M.BACK_PASS_R, M.INDIRECT_FREE_KICK_L, RIGHT, "after_back_pass_time"),
                (M.CATCH_FAULT_L, M.FREE_KICK_R, LEFT, "after_catch_fault_time"),
                (M.CATCH_FAULT_R, M.FREE_KICK_L, RIGHT, "after_catch_fault_time"),
            ):
                if mode == stop:
                    setattr(self, counter, getattr(self, counter) + 1)
                    if getattr(self, counter) > AFTER_STOP_WAIT - CLEAR_PLAYER_TIME:
                        self.clear_players_from_ball(side)
                    if getattr(self, counter) > AFTER_STOP_WAIT:
                        match.change_mode(free_kick)
                    return
        catcher = match.ball_catcher
        if (
            catcher is not None
            and mode not in _NO_CATCH_FAULT
            and not in_penalty_area(match.side_of(catcher), match.ball, match.params.ball_size)
        ):
            self._call_catch_fault(match.side_of(catcher), match.ball.copy())

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode != M.PLAY_ON:
            self.last_passer = self.before_last_passer = None
        # rcssserver tests the left modes twice here (``CatchRef::playModeChange``), so only a left
        # back pass or catch fault clears the catcher and restarts the count at this point; the
        # calls themselves (callBackPass, callCatchFault) do both for either side
        if mode == M.BACK_PASS_L:
            self.match.clear_ball_catcher()
            self.after_back_pass_time = 0
        elif mode == M.CATCH_FAULT_L:
            self.match.clear_ball_catcher()
            self.after_catch_fault_time = 0

    def _call_back_pass(self, side: int) -> None:
        match = self.match
        pos = move_out_of_goal_area(side, truncate_to_pitch(match.ball))
        match.clear_ball_catcher()
        match.place_ball(-side, pos, M.BACK_PASS_L if side == LEFT else M.BACK_PASS_R)
        self.last_passer = None
        self.after_back_pass_time = 0

    def _call_catch_fault(self, side: int, pos) -> None:
        match = self.match
        pos = move_out_of_penalty(side, truncate_to_pitch(pos))
        match.clear_ball_catcher()
        match.place_ball(-side, pos, M.CATCH_FAULT_L if side == LEFT else M.CATCH_FAULT_R)
        self.after_catch_fault_time = 0


class FoulRef(Referee):
    """``FoulRef`` for the tackles Touchline's actions can make (no intentional-foul flag): a
    successful tackle on an opponent who has the ball within its kickable area, dashed this cycle
    or the last, stands between the tackler and the ball and faces it, is called a charge with
    probability ``foul_detect_probability`` (``Referee::checkFoul``); the ball goes to the
    tackler's place (out of the goal areas and the fouled side's penalty area), then after 30
    cycles the fouled side's free kick, indirect in its opponent's penalty area."""

    def __init__(self, match: Match):
        super().__init__(match)
        self.after_foul_time = 0

    def tackle_taken(self, seat: int, foul: bool = False) -> None:
        """``FoulRef::tackleTaken`` and ``Referee::checkFoul``: ``foul`` is the tackle command's
        intentional-foul flag (``(tackle power on)``), which rcssserver keeps only when an opponent
        has the ball within its kickable area; each such opponent is charged, and the referee sees
        it with probability ``foul_detect_probability``. Without the flag, an opponent on the ball
        that dashed this cycle or the last, stands between the tackler and the ball and faces it
        is charged with that probability too."""
        match = self.match
        side = match.side_of(seat)
        params = match.params
        tackler, ball = match.player(seat), match.ball
        ball_dist2 = float(np.sum((ball - tackler) ** 2))
        ball_angle = math.atan2(ball[1] - tackler[1], ball[0] - tackler[0])
        reach = params.player_size + params.ball_size + params.kickable_margin
        charge = False
        for other in match.seats(-side):
            p = match.player(other)
            if float(np.sum((ball - p) ** 2)) > reach**2:
                continue  # the ball is not kickable for it
            if foul:
                charge |= bool(match.rng.random() < match.rules.foul_detect_probability)
                continue
            if not match.dashed(other):
                continue
            rel = p - tackler
            if float(np.sum(rel**2)) > ball_dist2:
                continue  # further than the ball
            along = rel[0] * math.cos(-ball_angle) - rel[1] * math.sin(-ball_angle)
            across = rel[0] * math.sin(-ball_angle) + rel[1] * math.cos(-ball_angle)
            if along < 0.0 or abs(across) > 2 * params.player_size:
                continue
            body = math.radians(match.world.body_angle[other])
            if abs(math.remainder(body - ball_angle, 2 * math.pi)) > math.pi / 2:
                continue
            charge |= bool(match.rng.random() < match.rules.foul_detect_probability)
        if charge:
            self._call_foul(seat)

    def _call_foul(self, seat: int) -> None:
        match = self.match
        side = match.side_of(seat)
        pos = move_out_of_goal_area(NEUTRAL, truncate_to_pitch(match.player(seat)))
        match.clear_ball_catcher()
        pos = move_out_of_penalty(-side, pos)
        match.place_ball(-side, pos, M.FOUL_CHARGE_L if side == LEFT else M.FOUL_CHARGE_R)
        self.after_foul_time = 0

    def analyse(self) -> None:
        match = self.match
        if match.mode not in _FOULS:
            return
        for foul, side in (
            (M.FOUL_CHARGE_L, LEFT),
            (M.FOUL_PUSH_L, LEFT),
            (M.FOUL_CHARGE_R, RIGHT),
            (M.FOUL_PUSH_R, RIGHT),
        ):
            if match.mode == foul:
                self.after_foul_time += 1
                if self.after_foul_time > AFTER_STOP_WAIT - CLEAR_PLAYER_TIME:
                    self.clear_players_from_ball(side)
                if self.after_foul_time > AFTER_STOP_WAIT:
                    in_box = in_penalty_area(side, match.ball, match.params.ball_size)
                    fouled = -side
                    if fouled == LEFT:
                        match.change_mode(M.INDIRECT_FREE_KICK_L if in_box else M.FREE_KICK_L)
                    else:
                        match.change_mode(M.INDIRECT_FREE_KICK_R if in_box else M.FREE_KICK_R)
                return

    def play_mode_change(self, mode: PlayMode) -> None:
        if mode in (M.FOUL_CHARGE_L, M.FOUL_CHARGE_R, M.FOUL_PUSH_L, M.FOUL_PUSH_R):
            self.after_foul_time = 0


__all__ = [
    "LEFT",
    "MODE_NAMES",
    "NEUTRAL",
    "RIGHT",
    "Call",
    "Match",
    "MatchRules",
    "PlayMode",
]
