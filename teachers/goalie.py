"""agent2d's goalie (HFO's goalie npc) re-written as a Touchline policy deciding from its own
low-level feature vector.

HFO's npc goalie is agent2d's ``RoleGoalie`` (HFO ``src/role_goalie.cpp``) on librcsc's world model.
Each cycle it

1. catches when the ball is within the catchable area (less 0.05 m), the catch ban is over and the
   ball is inside its penalty area less a metre (``RoleGoalie::execute``);
2. clears the ball when it is kickable and not catchable (``RoleGoalie::doKick``, ``Body_ClearBall``);
3. chases the ball when ``Bhv_GoalieChaseBall::is_ball_chase_situation`` says so, intercepting it
   (``Bhv_GoalieChaseBall::execute``, ``Body_Intercept``);
4. otherwise keeps its position (``Bhv_GoalieBasicMove``): a point on the line x = -49.8 where the line
   from the ball's predicted position to a point 7 m behind the goal centre crosses it, at a post
   when the ball is wide and deep (``getTargetPoint``), reached by sideways dashes with the body
   turned to +-90 degrees (``doCorrectX``, ``doCorrectBodyDir``, ``doGoToMovePoint``).

The trial ends on a catch in HFO (CAPTURED_BY_DEFENSE), so nothing after a catch is played.

What the world model gives agent2d and the vector does not is estimated from the vector: the
ball's and the players' positions and velocities come from the vector's angles, proximities and
velocity features; intercept cycles are librcsc's reach tests (``SelfInterceptV13``,
``PlayerIntercept::predict``) reduced to one turn then dashes along the ball's inertia path. The
simplifications are listed in docs/FIDELITY.md, "The goalie". Written with plain floats: it runs
every cycle of every trial.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim import features as F
from sim.actions import Catch, Dash, Kick, Tackle, Turn
from sim.params import ServerParams
from sim.policy import Policy
from sim.world import normalize_angle

_P = ServerParams()
HALF_LENGTH = _P.pitch_length / 2
GOAL_HALF_WIDTH = _P.goal_width / 2
PENALTY_X = -HALF_LENGTH + _P.penalty_area_length  #: ServerParam::ourPenaltyAreaLineX (-36)
PENALTY_HALF_WIDTH = _P.penalty_area_width / 2
#: ServerParam::catchableArea: the catch rectangle's diagonal, sqrt(1.2^2 + 0.5^2) = 1.3 m
CATCHABLE_AREA = math.hypot(_P.catchable_area_l, _P.catchable_area_w / 2)
KICKABLE_AREA = _P.player_size + _P.kickable_margin + _P.ball_size
DASH_RATE = _P.dash_power_rate  # effort 1: HFO's trials are short
#: PlayerType::realSpeedMax: the speed where a full dash's push equals the decay's loss (1.0 m/cycle)
REAL_SPEED_MAX = min(_P.player_speed_max, _P.player_accel_max, _P.max_power * DASH_RATE) / (1 - _P.player_decay)
STAMINA_INC = _P.stamina_inc_max  #: PlayerType::staminaIncMax times a full recovery


def _cumulative_dash() -> list[float]:
    """PlayerType::cyclesToReachDistance's table: the distance full dashes from rest cover in n cycles."""
    covered, speed, table = 0.0, 0.0, [0.0]
    for _ in range(100):
        speed = min(_P.player_speed_max, speed + _P.max_power * DASH_RATE)
        covered += speed
        table.append(covered)
        speed *= _P.player_decay
    return table


_DASH_TABLE = _cumulative_dash()


#: the distance factors of n cycles of inertia, sum of decay^k for k < n, for the ball and a player
_INERTIA = {decay: [(1.0 - decay**n) / (1.0 - decay) for n in range(101)] for decay in (_P.ball_decay, _P.player_decay)}


def _inertia(x, y, vx, vy, decay, n):
    """The position after n cycles of inertia (inertia_n_step_point; n <= 100)."""
    if n <= 0:
        return x, y
    factor = _INERTIA[decay][int(n)]
    return x + vx * factor, y + vy * factor


#: what the reach kernels read, passed as arguments: numba would freeze globals into its cache, which
#: notices changes to this file only (the parameters live in sim/params.py)
_BALL_FACTORS = np.array(_INERTIA[_P.ball_decay])
_REACH_TABLES = (
    np.array(_INERTIA[_P.player_decay]),
    np.array(_DASH_TABLE),  # PlayerType::cyclesToReachDistance's table
    np.array([REAL_SPEED_MAX, KICKABLE_AREA, CATCHABLE_AREA, PENALTY_X, PENALTY_HALF_WIDTH, _P.back_dash_rate]),
)
_SPEED, _KICKABLE, _CATCHABLE, _PENALTY_X, _PENALTY_Y, _BACK_DASH = range(6)  #: indices of the constants


@njit(cache=True)
def _cycles_to_reach(distance, dash_table, real_speed_max):
    """Full-power dash cycles from rest to cover ``distance`` (PlayerType::cyclesToReachDistance)."""
    if distance <= 0.0:
        return 0
    for n in range(dash_table.shape[0]):
        if dash_table[n] >= distance:
            return n
    return dash_table.shape[0] + int((distance - dash_table[-1]) / real_speed_max)


@njit(cache=True)
def _turn_angle(dx, dy, body):
    """|direction of (dx, dy) - body| in degrees, in [0, 180]."""
    return abs(normalize_angle(math.degrees(math.atan2(dy, dx)) - body))


@njit(cache=True)
def _self_reach(x, y, vx, vy, body, ball_dist, path_x, path_y, player_factors, dash_table, c):
    """SelfInterceptV13::predict, reduced: the first cycle whose ball position the goalie reaches with
    at most one turn then full dashes (forward, or backward when the ball is behind it), its control
    area the catchable area (less librcsc's 0.15 m buffer) while the ball is in its penalty area; one
    past the path when none. ``c``: the constants of ``_REACH_TABLES``."""
    speed = c[_SPEED]
    for n in range(path_x.shape[0]):
        bx, by = path_x[n], path_y[n]
        in_area = bx < c[_PENALTY_X] and abs(by) < c[_PENALTY_Y]
        control = (c[_CATCHABLE] - 0.15) if in_area else c[_KICKABLE]
        if n == 0 and ball_dist < control:
            return 0
        sx, sy = x + vx * player_factors[n], y + vy * player_factors[n]
        distance = math.hypot(bx - sx, by - sy)
        if distance < control:
            return n
        if distance - control > speed * n + 0.5:
            continue
        angle = _turn_angle(bx - sx, by - sy, body)
        back = angle > 100.0 and distance < 5.0  # SelfInterceptV13::BACK_DASH_THR_ANGLE
        if back:
            angle = 180.0 - angle
        margin = max(12.5, math.degrees(math.asin(min(1.0, control / distance))))  # MIN_TURN_THR
        turns = 1 if angle > margin else 0
        dash = _cycles_to_reach((distance - control) / (c[_BACK_DASH] if back else 1.0), dash_table, speed)
        if turns + dash <= n:
            return n
    return path_x.shape[0]


@njit(cache=True)
def _player_reach(px, py, vx, vy, body, path_x, path_y, player_factors, dash_table, c):
    """PlayerIntercept::predict: the first cycle whose ball position the player reaches with one turn
    (when the ball is off its body direction) then full dashes; one past the path when none."""
    speed, kickable = c[_SPEED], c[_KICKABLE]
    for n in range(path_x.shape[0]):
        bx, by = path_x[n], path_y[n]
        if kickable + speed * n + 0.5 < math.hypot(bx - px, by - py):
            continue
        ix, iy = (px + vx * player_factors[n], py + vy * player_factors[n]) if n > 0 else (px, py)
        distance = math.hypot(bx - ix, by - iy)
        margin = 180.0 if distance <= kickable else math.degrees(math.asin(kickable / distance))
        angle = _turn_angle(bx - ix, by - iy, body)
        if distance < 5.0 and angle > 90.0:
            angle = 180.0 - angle
        turns = 1 if angle > max(margin, 12.0) else 0
        if turns + _cycles_to_reach(distance - kickable, dash_table, speed) <= n:
            return n
    return path_x.shape[0]


def _angle(dx, dy) -> float:
    return math.degrees(math.atan2(dy, dx))


def _diff(a, b) -> float:
    """|a - b| as angles, in [0, 180]."""
    return abs(normalize_angle(a - b))


class Agent2dGoalie(Policy):
    """agent2d's goalie (HFO's goalie npc), deciding from its low-level feature vector. Frame: the
    defense's, its own goal at x = -52.5."""

    name = "goalie"
    #: RoleGoalie::execute: catch when the ball is this much inside the catchable area
    catch_margin = 0.05
    #: Bhv_GoalieBasicMove::getTargetPoint: the line it keeps, the line at the posts, the point behind the goal
    base_move_x = -49.8
    danger_move_x = -51.5
    x_back = 7.0
    ball_pred_cycle = 5
    y_buf = 0.5
    #: Bhv_BasicTackle(0.8, 90): the least success probability of a tackle it tries
    tackle_probability = 0.8
    #: how fast it believes an unlisted opponent runs after the ball (m/cycle; a full dash: 1.0)
    carrier_speed = REAL_SPEED_MAX
    #: how far ahead the intercept tables look (librcsc's ball cache: 50 cycles for this use)
    max_cycle = 50

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self._since_catch = 1_000  # cycles since its last catch command (SelfObject::catchTime)
        self._carrier, self._carrier_age = None, 0  # where an opponent last had the ball, and when

    # -- what the vector says ---------------------------------------------------------------------

    def _read(self, o) -> None:
        body = math.atan2(o[F.SELF_BODY_SIN], o[F.SELF_BODY_COS])
        self.body = math.degrees(body)
        heading = body + math.atan2(o[F.PITCH_CENTRE], o[F.PITCH_CENTRE + 1])
        d = F.distance_from_proximity(o[F.PITCH_CENTRE + 2])
        self.x, self.y = -d * math.cos(heading), -d * math.sin(heading)
        self.vx = self.vy = 0.0
        if o[F.SELF_VELOCITY_VALID] > 0:
            speed = F.denormalize(o[F.SELF_SPEED], *F.SELF_SPEED_RANGE)
            # HFO's index 2 is sin(body - velocity direction)
            direction = body - math.atan2(o[F.SELF_VELOCITY_ANGLE_SIN], o[F.SELF_VELOCITY_ANGLE_COS])
            self.vx, self.vy = speed * math.cos(direction), speed * math.sin(direction)
        self.stamina = F.denormalize(o[F.STAMINA], 0.0, _P.stamina_max)
        self.ball_dist = F.distance_from_proximity(o[F.BALL_PROXIMITY])
        self.ball_dir = math.degrees(math.atan2(o[F.BALL_ANGLE_SIN], o[F.BALL_ANGLE_COS]))  # relative
        ball_heading = body + math.radians(self.ball_dir)
        self.bx = self.x + self.ball_dist * math.cos(ball_heading)
        self.by = self.y + self.ball_dist * math.sin(ball_heading)
        self.bvx = self.bvy = 0.0
        if o[F.BALL_VELOCITY_VALID] > 0:
            speed = F.denormalize(o[F.BALL_SPEED], *F.BALL_SPEED_RANGE)
            self.bvx, self.bvy = speed * o[F.BALL_VELOCITY_COS], speed * o[F.BALL_VELOCITY_SIN]
        layout = F.LowLevelLayout(self.spec.teammates, self.spec.opponents)
        self.opponents = []  # (x, y, vx, vy, body degrees)
        for k in range(self.spec.opponents):
            base = layout.opponent(k)
            if not (o[base] or o[base + 1] or o[base + 2]):
                continue  # not known: zeros
            heading = body + math.atan2(o[base + F.PLAYER_ANGLE_SIN], o[base + F.PLAYER_ANGLE_COS])
            r = F.distance_from_proximity(o[base + F.PLAYER_PROXIMITY])
            speed = F.denormalize(o[base + F.PLAYER_SPEED], *F.PLAYER_SPEED_RANGE) if o[base + F.PLAYER_SPEED] else 0.0
            self.opponents.append(
                (
                    self.x + r * math.cos(heading),
                    self.y + r * math.sin(heading),
                    speed * o[base + F.PLAYER_VELOCITY_COS],
                    speed * o[base + F.PLAYER_VELOCITY_SIN],
                    math.degrees(math.atan2(o[base + F.PLAYER_BODY_SIN], o[base + F.PLAYER_BODY_COS])),
                )
            )
        # librcsc zeroes the ball's velocity while an opponent may kick it (BallObject::
        # setOpponentControlEffect), and HFO's vector shows that zero: the one sign of a kickable
        # opponent that the vector carries in both modes, since it lists only players at x > 0
        controlled = o[F.BALL_VELOCITY_VALID] > 0 and o[F.BALL_SPEED] <= -1.0 + 1e-9  # speed 0
        controlled = controlled and o[F.KICKABLE] <= 0
        if controlled or self._carrier is None:
            self._carrier, self._carrier_age = (self.bx, self.by), 0
        else:
            self._carrier_age += 1
        if not self.opponents:
            self.opponents.append(self._estimated_carrier())
        self.opponents.sort(key=lambda p: math.hypot(p[0] - self.bx, p[1] - self.by))  # opponentsFromBall
        self.opp_ball_dist = math.hypot(self.opponents[0][0] - self.bx, self.opponents[0][1] - self.by)
        # WorldModel::existKickableOpponent
        self.kickable_opponent = controlled or self.opp_ball_dist < KICKABLE_AREA
        bx, by, bvx, bvy = self.bx, self.by, self.bvx, self.bvy
        ball_factors = _BALL_FACTORS[: self.max_cycle + 1]
        self._path_x, self._path_y = bx + bvx * ball_factors, by + bvy * ball_factors
        self.ball_path = list(zip(self._path_x.tolist(), self._path_y.tolist(), strict=True))
        self.self_min = self._self_reach_cycle()
        reaches = [self._opponent_reach(p) for p in self.opponents]
        self.opp_min = 0 if self.kickable_opponent else min(reaches, default=1000)

    def _estimated_carrier(self):
        """Where the opponent is when the vector does not list it (HFO lists only players at x > 0 of
        the goalie's frame, so never an attacker in its half): it last had the ball where the ball's
        velocity last read zero and has since run after the ball at full speed."""
        (cx, cy), age = self._carrier, self._carrier_age
        dx, dy = self.bx - cx, self.by - cy
        gap = math.hypot(dx, dy)
        run = min(gap, self.carrier_speed * age)
        if gap > 1e-9:
            cx, cy = cx + dx * run / gap, cy + dy * run / gap
        return cx, cy, 0.0, 0.0, _angle(dx, dy) if gap > 1e-9 else 0.0

    def _in_penalty_area(self, x, y) -> bool:
        return x < PENALTY_X and abs(y) < PENALTY_HALF_WIDTH

    def _self_reach_cycle(self) -> int:
        """SelfInterceptV13::predict, reduced (``_self_reach``)."""
        return _self_reach(
            self.x, self.y, self.vx, self.vy, self.body, self.ball_dist, self._path_x, self._path_y, *_REACH_TABLES
        )

    def _opponent_reach(self, player) -> int:
        """PlayerIntercept::predict (``_player_reach``)."""
        return _player_reach(*player, self._path_x, self._path_y, *_REACH_TABLES)

    def _ball_at(self, n):
        return self.ball_path[min(max(n, 0), self.max_cycle)]

    # -- RoleGoalie::execute --------------------------------------------------------------------

    def act(self, observation):
        o = observation.tolist() if hasattr(observation, "tolist") else observation  # plain floats: faster
        if not hasattr(self, "_since_catch"):
            self.reset(self.spec)
        self._since_catch += 1
        if o[F.BALL_POSITION_VALID] <= 0:
            return Turn(60.0)  # agent2d's Neck_ScanField / body search: look for the ball
        self._read(o)
        if (
            self._since_catch > _P.catch_ban_cycle
            and self.ball_dist < CATCHABLE_AREA - self.catch_margin
            and -HALF_LENGTH <= self.bx <= PENALTY_X - 1.0
            and abs(self.by) < PENALTY_HALF_WIDTH - 1.0
        ):
            self._since_catch = 0
            return Catch(self.ball_dir)
        if o[F.KICKABLE] > 0:
            return self._clear_ball()
        tackle = self._tackle()
        if tackle is not None:
            return tackle
        if self._chase_situation():
            return self._chase()
        return self._basic_move()

    def _clear_ball(self):
        """Body_ClearBall: a full kick up the pitch, away from the nearest opponent's side."""
        side = 1.0 if self.by >= 0 else -1.0
        return Kick(100.0, normalize_angle(_angle(1.0, 0.6 * side) - self.body))

    def _tackle(self):
        """Bhv_BasicTackle(0.8, 90): tackle when it succeeds with probability >= 0.8 and the
        opponent holds the ball or the ball would cross the goal line between the posts; the push
        sends the ball up the pitch (rcssserver's tackle probability, ``Player::tackle``)."""
        rel = math.radians(self.ball_dir)
        along, across = self.ball_dist * math.cos(rel), self.ball_dist * math.sin(rel)
        if along <= 0.0 or along > _P.tackle_dist or abs(across) > _P.tackle_width:
            return None
        fail = (along / _P.tackle_dist) ** _P.tackle_exponent + (abs(across) / _P.tackle_width) ** _P.tackle_exponent
        if 1.0 - fail < self.tackle_probability:
            return None
        into_goal = False
        bx, by = self._ball_at(self.self_min)
        if bx < -HALF_LENGTH and self.bvx < 0.0:
            y = self.by + self.bvy * (-HALF_LENGTH - self.bx) / self.bvx
            into_goal = abs(y) < GOAL_HALF_WIDTH + 1.0
        if not (self.kickable_opponent or into_goal or self.opp_min < self.self_min - 3):
            return None
        return Tackle(normalize_angle(-self.body))  # push towards +x, the opponent's side

    # -- Bhv_GoalieChaseBall ----------------------------------------------------------------------

    def _chase_situation(self) -> bool:
        """Bhv_GoalieChaseBall::is_ball_chase_situation (1 v n: no teammates to leave the ball to)."""
        self_min, opp_min = self.self_min, self.opp_min
        next_x, next_y = self.bx + self.bvx, self.by + self.bvy
        if next_x < -HALF_LENGTH + 8.0 and abs(next_y) < GOAL_HALF_WIDTH + 3.0:  # very dangerous area
            if self.ball_dist < 3.0 and self_min <= 3:
                return True
            return not (self_min > opp_min + 3 and opp_min < 7)
        if self._shoot_moving() and self_min < opp_min:
            return True
        ix, iy = self._ball_at(self_min)
        pen_thr = max(1.0, self.ball_dist * 0.1 + 1.0)
        if abs(iy) > PENALTY_HALF_WIDTH - pen_thr or ix > PENALTY_X - pen_thr:
            return False
        if opp_min <= self_min - 2:
            return False
        my_dist = math.hypot(ix - self.x, iy - self.y)
        opp_dist = min((math.hypot(ix - p[0], iy - p[1]) for p in self.opponents), default=10_000.0)
        return not opp_dist < my_dist - 2.0

    def _shoot_moving(self) -> bool:
        """Bhv_GoalieChaseBall::is_ball_shoot_moving: a ball on its way into the goal."""
        if self.ball_dist > 30.0 or self.bx > -34.5 or self.kickable_opponent:
            return False
        if abs(self.bvx) < 0.1:
            return self.bx < -46.0 and abs(self.by) < GOAL_HALF_WIDTH + 2.0
        y = self.by + self.bvy * (-HALF_LENGTH - self.bx) / self.bvx
        if abs(y) < GOAL_HALF_WIDTH + 2.0 and self.bx < -40.0 and abs(self.by) < 15.0:
            end_x = self.bx + self.bvx / (1.0 - _P.ball_decay)
            return math.hypot(self.bvx, self.bvy) > 0.5 and end_x < -HALF_LENGTH + 2.0
        return False

    def _chase(self):
        """Bhv_GoalieChaseBall::execute: intercept when the intercept point is well inside the
        penalty area; else slide along its x to where the ball's line crosses it."""
        ix, iy = self._ball_at(self.self_min)
        pen_thr = max(1.0, self.ball_dist * 0.1 + 1.0)
        inside = ix > -HALF_LENGTH - 1.0 and ix < PENALTY_X - pen_thr and abs(iy) < PENALTY_HALF_WIDTH - pen_thr
        if inside:
            return self._intercept()
        speed = math.hypot(self.bvx, self.bvy)
        line_dist = self._ball_line_distance()
        crossing = None
        if abs(self.bvx) > 1e-6 and speed > 1e-6:
            crossing = (self.x, self.by + self.bvy * (self.x - self.bx) / self.bvx)
        if crossing is None or line_dist < CATCHABLE_AREA * 0.8 or abs(crossing[1]) > GOAL_HALF_WIDTH + 3.0:
            if not self.kickable_opponent:
                if (
                    self.self_min <= self.opp_min + 2
                    and ix > -HALF_LENGTH - 2.0
                    and ix < PENALTY_X - pen_thr
                    and abs(iy) < PENALTY_HALF_WIDTH - pen_thr
                ):
                    return self._intercept()
                return self._go_to_catch_point(self.bx, self.by)
            if crossing is None:
                return self._basic_move()
        cx, cy = crossing
        if (
            abs(cx) > HALF_LENGTH + CATCHABLE_AREA
            or cx > PENALTY_X - CATCHABLE_AREA
            or abs(cy) > PENALTY_HALF_WIDTH - CATCHABLE_AREA
        ):
            return self._intercept()
        fx, fy = _inertia(self.x, self.y, self.vx, self.vy, _P.player_decay, 100)
        if math.hypot(cx - fx, cy - fy) < max(0.5, 0.2 + self.ball_dist * 0.1):
            return self._stop_dash()
        if self.bx > -35.0:
            cy = 0.0 if self.by * cy < 0.0 else cy * 0.5
        return self._go_to_catch_point(cx, cy)

    def _ball_line_distance(self) -> float:
        speed = math.hypot(self.bvx, self.bvy)
        if speed < 1e-6:
            return math.hypot(self.x - self.bx, self.y - self.by)
        return abs((self.x - self.bx) * self.bvy - (self.y - self.by) * self.bvx) / speed

    def _intercept(self):
        """Body_Intercept: to the ball's position at its reach cycle, turning first when the point is
        off its body direction, dashing backwards to a point close behind it."""
        ix, iy = self._ball_at(self.self_min)
        dx, dy = ix - self.x, iy - self.y
        distance = math.hypot(dx, dy)
        relative = normalize_angle(_angle(dx, dy) - self.body)
        back = abs(relative) > 100.0 and distance < 5.0
        off = 180.0 - abs(relative) if back else abs(relative)
        control = CATCHABLE_AREA - 0.15 if self._in_penalty_area(ix, iy) else KICKABLE_AREA
        margin = max(12.5, math.degrees(math.asin(min(1.0, control / max(distance, 1e-6)))))
        if off > margin:
            return Turn(normalize_angle(relative + 180.0) if back else relative)
        return Dash(-100.0 if back else 100.0, 0.0)

    def _go_to_catch_point(self, tx, ty):
        """Bhv_GoalieChaseBall::doGoToCatchPoint: forward or backward dash when the point is within
        the catchable width of the body line, else a turn for the nearer of the two."""
        dx, dy = tx - self.x, ty - self.y
        relative = normalize_angle(_angle(dx, dy) - self.body)
        buf = abs(math.degrees(math.atan2(CATCHABLE_AREA * 0.9, math.hypot(dx, dy))))
        if abs(relative) < buf:
            return Dash(100.0, 0.0)
        if abs(relative) > 180.0 - buf:
            return Dash(_P.min_dash_power, 0.0)
        if abs(relative) < 90.0:
            return Turn(relative)
        return Turn(normalize_angle(relative - 180.0))

    def _stop_dash(self):
        """Body_StopDash: a dash that cancels the velocity along the body."""
        along = self.vx * math.cos(math.radians(self.body)) + self.vy * math.sin(math.radians(self.body))
        power = max(_P.min_dash_power, min(_P.max_power, -along / DASH_RATE))
        return Dash(power, 0.0) if abs(along) > 0.01 else Turn(0.0)

    # -- Bhv_GoalieBasicMove ----------------------------------------------------------------------

    def target_point(self) -> tuple[float, float]:
        """Bhv_GoalieBasicMove::getTargetPoint, in the defense's frame."""
        reach = 0 if self.kickable_opponent else self.opp_min  # no teammates in 1 v n
        base_x, base_y = (self.bx, self.by) if self.kickable_opponent else self._ball_at(reach)
        if base_y > GOAL_HALF_WIDTH + 3.0:
            angle = _angle(-HALF_LENGTH - base_x, GOAL_HALF_WIDTH - base_y)
            if -140.0 < angle < -90.0:
                return self.danger_move_x, GOAL_HALF_WIDTH + 0.001
        elif base_y < -GOAL_HALF_WIDTH - 3.0:
            angle = _angle(-HALF_LENGTH - base_x, -GOAL_HALF_WIDTH - base_y)
            if 90.0 < angle < 140.0:
                return self.danger_move_x, -GOAL_HALF_WIDTH - 0.001
        if base_x < -HALF_LENGTH + 8.0 and abs(base_y) > GOAL_HALF_WIDTH + 2.0:
            return self.base_move_x, GOAL_HALF_WIDTH - 0.1 if base_y >= 0.0 else -(GOAL_HALF_WIDTH - 0.1)
        behind_x = -HALF_LENGTH - self.x_back
        if self.kickable_opponent:
            point_x, point_y = base_x, base_y
        else:
            cycles = min(self.ball_pred_cycle, self.opp_min)
            point_x, point_y = _inertia(base_x, base_y, self.bvx, self.bvy, _P.ball_decay, cycles)
        point_x = max(point_x, behind_x + 0.1)
        move_y = point_y * (self.base_move_x - behind_x) / (point_x - behind_x)
        limit = GOAL_HALF_WIDTH - self.y_buf
        return self.base_move_x, min(max(move_y, -limit), limit)

    def _basic_dash_power(self, mx) -> float:
        """Bhv_GoalieBasicMove::getBasicDashPower."""
        if abs(self.x - mx) > 3.0:
            return _P.max_power
        if self.bx > -30.0:
            return STAMINA_INC * (0.5 if self.stamina < _P.stamina_max * 0.9 else 1.0)
        if self.bx > PENALTY_X:
            if abs(self.by) > 20.0:
                return STAMINA_INC
            if self.bvx > 1.0:
                return STAMINA_INC * 0.5
            if self.opp_min <= 3:
                return _P.max_power
            if self.stamina < _P.stamina_max * 0.7:
                return STAMINA_INC * 0.7
            return _P.max_power * 0.6
        if abs(self.by) < 15.0 or self.by * self.y < 0.0:
            return _P.max_power
        return STAMINA_INC

    def _basic_move(self):
        mx, my = self.target_point()
        for step in (
            self._prepare_deep_cross,
            self._stop_at_move_point,
            self._dangerous_state,
            self._correct_x,
            lambda x, y: self._correct_body_dir(x, y, consider_opponent=True),
            self._go_to_move_point,
            lambda x, y: self._correct_body_dir(x, y, consider_opponent=False),
        ):
            action = step(mx, my)
            if action is not None:
                return action
        return Turn(0.0)

    def _goal_to_ball_angle(self) -> float:
        return abs(_angle(self.bx + HALF_LENGTH, self.by))

    def _prepare_deep_cross(self, mx, my):
        if abs(my) < GOAL_HALF_WIDTH - 0.8 or self._goal_to_ball_angle() < 60.0:
            return None
        fx, fy = _inertia(self.x, self.y, self.vx, self.vy, _P.player_decay, 100)
        threshold = max(0.5, self.ball_dist * 0.1)
        if math.hypot(mx - fx, my - fy) > threshold:
            return self._go_to_point_look_ball(mx, my, threshold, self._basic_dash_power(mx))
        return Turn(normalize_angle((10.0 if self.by < 0.0 else -10.0) - self.body))

    def _stop_at_move_point(self, mx, my):
        threshold = max(0.5, self.ball_dist * 0.1)
        if math.hypot(self.x - mx, self.y - my) >= threshold:
            return None
        fx, fy = _inertia(self.x, self.y, self.vx, self.vy, _P.player_decay, 100)
        if math.hypot(fx - mx, fy - my) < threshold:
            return None
        return self._stop_dash()

    def _dangerous_state(self, mx, my):
        next_x, next_y = self.bx + self.bvx, self.by + self.bvy
        if not (abs(mx - self.x) > 0.5 and next_x < -HALF_LENGTH + 11.0 and abs(next_y) < GOAL_HALF_WIDTH + 1.0):
            return None
        if not self.opponents or self.opp_ball_dist >= 2.0:
            return None
        block_x, block_y = min(self.opponents[0][0] - 2.5, self.x), my
        action = self._go_to_move_point(block_x, block_y)
        if action is not None:
            return action
        return self._go_to_point_look_ball(mx, my, max(0.5, self.ball_dist * 0.1), _P.max_power)

    def _correct_x(self, mx, my):
        if abs(mx - self.x) < 0.5:
            return None
        if not ((not self.kickable_opponent and self.opp_min >= 4) or self.ball_dist > 18.0):
            return None
        power = self._basic_dash_power(mx)
        if not self.kickable_opponent and self.ball_dist > 30.0:
            action = self._go_to_point(mx, my, 0.5, power)
            if action is None:  # there: face along the goal line
                action = Turn(normalize_angle((90.0 if self.body > 0 else -90.0) - self.body))
            return action
        return self._go_to_point_look_ball(mx, my, 0.5, power)

    def _correct_body_dir(self, mx, my, consider_opponent: bool):
        target = -90.0 if self.by + self.bvy < 0.0 else 90.0
        if _diff(self.body, target) < 5.0 or self._goal_to_ball_angle() >= 60.0:
            return None
        if (
            not consider_opponent
            or self.opp_ball_dist > 7.0
            or self.ball_dist > 20.0
            or (abs(my - self.y) < 1.0 and not self.kickable_opponent)
        ):
            return Turn(normalize_angle(target - self.body))
        return None

    def _go_to_move_point(self, mx, my):
        threshold = max(0.5, self.ball_dist * 0.08)
        y_diff = abs(my - self.y)
        if y_diff < threshold:
            return None
        power = self._basic_dash_power(mx)
        if abs(abs(self.body) - 90.0) < 7.0:  # facing along the goal line: dash sideways to the point
            power = min(power, y_diff / DASH_RATE)
            if (my > self.y) == (self.body < 0.0):
                power = -power
            return Dash(max(_P.min_dash_power, min(_P.max_power, power)), 0.0)
        return self._go_to_point_look_ball(mx, my, threshold, power)

    def _go_to_point_look_ball(self, tx, ty, threshold, power):
        """Bhv_GoToPointLookBall: go to the point facing it while the ball stays within the neck's
        reach of that direction, else back up to it facing away from it."""
        fx, fy = _inertia(self.x, self.y, self.vx, self.vy, _P.player_decay, 100)
        if math.hypot(tx - fx, ty - fy) < threshold:
            return Turn(0.0)
        nx, ny = self.x + self.vx, self.y + self.vy
        ball_next_x, ball_next_y = self.bx + self.bvx, self.by + self.bvy
        gap = _diff(_angle(tx - nx, ty - ny), _angle(ball_next_x - nx, ball_next_y - ny))
        if gap < 90.0 - 5.0:  # ServerParam::maxNeckAngle - 5
            action = self._go_to_point(tx, ty, threshold, power)
            return action if action is not None else Turn(self.ball_dir)
        reverse = _angle(nx - tx, ny - ty)
        margin = max(6.0, abs(math.degrees(math.atan2(CATCHABLE_AREA, math.hypot(tx - nx, ty - ny)))))
        if _diff(reverse, self.body) > margin:
            return Turn(normalize_angle(reverse - self.body))
        return Dash(-power, 0.0)

    def _go_to_point(self, tx, ty, threshold, power):
        """Body_GoToPoint2010: turn when the point is off the body by more than the threshold's angle
        (15 degrees at least; backwards when it is within 2 m behind), else the dash that brings it
        there with its inertia."""
        fx, fy = _inertia(self.x, self.y, self.vx, self.vy, _P.player_decay, 100)
        dx, dy = tx - fx, ty - fy
        distance = math.hypot(dx, dy)
        if distance < threshold:
            return None
        moment = normalize_angle(_angle(dx, dy) - self.body)
        back = abs(moment) > 90.0 and distance < 2.0
        if back:
            moment = normalize_angle(moment + 180.0)
        turn_threshold = max(15.0, math.degrees(math.asin(threshold / distance)) if threshold < distance else 180.0)
        if abs(moment) >= turn_threshold:
            return Turn(moment)
        heading = math.radians(self.body + (180.0 if back else 0.0))
        along = dx * math.cos(heading) + dy * math.sin(heading)
        first_speed = min(_P.player_speed_max, max(-_P.player_speed_max, along * (1.0 - _P.player_decay)))
        accel = first_speed - (self.vx * math.cos(heading) + self.vy * math.sin(heading))
        if abs(accel) < 0.05:
            return None
        dash = min(accel / DASH_RATE, power)
        dash = -dash if back else dash
        return Dash(max(_P.min_dash_power, min(_P.max_power, dash)), 0.0)
