"""Hand-coded HFO players. Each decides from its own low-level feature vector only (no privileged
state), so any of them can label whatever state a learner reaches.

Angles in a feature vector are (sin, cos) pairs relative to the body; positions are recovered from
landmark directions and proximities (self-localisation is exact, see sim.perception), by
``sim.highlevel.View``, which HFO's high-level actions read too.
"""

from __future__ import annotations

import math

import numpy as np

from sim import features as F
from sim.actions import Catch, Dash, Kick, Turn
from sim.geometry import PITCH
from sim.highlevel import View
from sim.highlevel import face_then_dash as _face_then_dash
from sim.policy import Policy
from sim.world import normalize_angle

GOAL_X, POST_Y = PITCH.half_length, PITCH.goal_half_width


def _length(vector) -> float:
    return math.hypot(vector[0], vector[1])


class ThesisTeacher(Policy):
    """The thesis's hand-coded HFO offense teacher: shoot at the top post when near the goal,
    dribble towards the goal centre otherwise, dash towards the ball when it is not kickable.
    It never turns or tackles."""

    name = "teacher"
    #: goal-centre proximity above which it shoots (about 17.2 m). The thesis's text says 0.5, which
    #: in HFO's feature encoding is 21.5 m and scores 17.5% against HFO's goalie npc in the real HFO,
    #: not the thesis's 44.4%; 0.6 is the threshold closest to the thesis's four outcome rates on
    #: tuning seeds (bench/teacher_sweep.py; docs/FIDELITY.md, "The thesis teacher").
    shoot_proximity = 0.6

    def act(self, observation):
        o = observation
        if o[F.KICKABLE] > 0:
            if o[F.GOAL_CENTRE + 2] > self.shoot_proximity:
                return Kick(100.0, F.angle_of(o[F.GOAL_POST_TOP], o[F.GOAL_POST_TOP + 1]))
            return Kick(20.0, F.angle_of(o[F.GOAL_CENTRE], o[F.GOAL_CENTRE + 1]))
        if o[F.BALL_POSITION_VALID] > 0:
            return Dash(100.0, F.angle_of(o[F.BALL_ANGLE_SIN], o[F.BALL_ANGLE_COS]))
        return Dash(100.0, 0.0)


class StrongOffense(Policy):
    """An agent2d-like offense player: runs onto the ball facing it, dribbles around the nearest
    defender towards the goal, shoots at the corner the goalie leaves open, passes to a teammate who
    is clearly better placed."""

    name = "offense"
    shoot_distance = 22.0
    pressure_distance = 10.0  #: an opponent this close makes it shoot from up to 30 m
    dribble_power = 25.0

    def act(self, observation):
        view = View(observation, self.spec)
        if not view.ball_known:
            return Turn(60.0)
        me, ball = view.position, view.ball
        opponents = view.players("opponents")
        if view.kickable:
            goal = np.array([GOAL_X, 0.0])
            keeper_close = any(_length(o - me) < self.pressure_distance for o in opponents)
            if _length(goal - me) < self.shoot_distance or (keeper_close and _length(goal - me) < 30.0):
                return Kick(100.0, view.direction_to(self._open_corner(me, opponents)))
            mate = self._open_teammate(me, view.players("teammates"), opponents)
            if mate is not None:
                distance = _length(mate - me)
                return Kick(min(100.0, 25.0 + 3.0 * distance), view.direction_to(mate))
            return Kick(self.dribble_power, view.direction_to(self._dribble_target(me, opponents)))
        target = ball + 2.0 * view.ball_velocity  # meet the ball where it will be
        return _face_then_dash(view, view.direction_to(target), tolerance=35.0)

    @staticmethod
    def _open_corner(me, opponents):
        """A point just inside the post on the side the goalie (the opponent nearest the goal
        centre) leaves open."""
        keeper = min(opponents, key=lambda o: _length(o - np.array([GOAL_X, 0.0])), default=None)
        aim = POST_Y - 1.2
        if keeper is None:
            return np.array([GOAL_X, 0.0])
        # the goalie's offset from the shooting line to the goal centre decides the open side
        line_y = me[1] + (0.0 - me[1]) * (keeper[0] - me[0]) / max(1e-6, GOAL_X - me[0])
        return np.array([GOAL_X, aim if keeper[1] < line_y else -aim])

    @staticmethod
    def _dribble_target(me, opponents):
        goal = np.array([GOAL_X, 0.0])
        direction = (goal - me) / max(1e-6, _length(goal - me))
        if opponents:
            nearest = min(opponents, key=lambda o: _length(o - me))
            offset = nearest - me
            distance = _length(offset)
            if distance < 10.0 and float(np.dot(offset, direction)) > 0:
                # sidestep: turn the dribble away from the defender
                side = np.array([-direction[1], direction[0]])
                sign = -1.0 if float(np.dot(offset, side)) > 0 else 1.0
                direction = direction + sign * side * (1.2 - distance / 10.0)
        return me + 6.0 * direction / max(1e-6, _length(direction))

    @staticmethod
    def _open_teammate(me, mates, opponents):
        goal = np.array([GOAL_X, 0.0])
        my_goal_distance = _length(goal - me)
        best = None
        for mate in mates:
            if _length(goal - mate) > my_goal_distance - 8.0:
                continue
            blocked = any(_length(o - mate) < 4.0 for o in opponents)
            if not blocked:
                best = mate if best is None or mate[0] > best[0] else best
        return best


class Goalie(Policy):
    """Keeps between the ball and the centre of its goal, comes out to intercept a ball that is
    close or coming at the goal, catches what it can reach.

    In its own frame the defense attacks x = +52.5, so its own goal is at x = -52.5. Written with
    plain floats: it runs every cycle of every trial."""

    name = "goalie"
    #: how far out of its goal it stands, as a fraction of the ball's distance (capped)
    depth_fraction = 0.12
    max_depth = 6.0
    #: distance within which it leaves its line to attack the ball
    intercept_distance = 12.0
    #: how many cycles ahead it aims when intercepting
    lead_cycles = 3.0

    def act(self, observation):
        o = observation
        if o[F.BALL_POSITION_VALID] <= 0:
            return Turn(60.0)
        body = math.atan2(o[F.SELF_BODY_SIN], o[F.SELF_BODY_COS])
        heading = body + math.atan2(o[F.PITCH_CENTRE], o[F.PITCH_CENTRE + 1])
        d = F.distance_from_proximity(o[F.PITCH_CENTRE + 2])
        x, y = -d * math.cos(heading), -d * math.sin(heading)
        ball_relative = math.atan2(o[F.BALL_ANGLE_SIN], o[F.BALL_ANGLE_COS])
        distance = F.distance_from_proximity(o[F.BALL_PROXIMITY])
        ball_x, ball_y = x + distance * math.cos(body + ball_relative), y + distance * math.sin(body + ball_relative)
        if distance <= 1.3:
            return Catch(math.degrees(ball_relative))

        def towards(tx, ty):
            return normalize_angle(math.degrees(math.atan2(ty - y, tx - x) - body))

        if distance < self.intercept_distance:
            if distance > 3.0 and o[F.BALL_VELOCITY_VALID] > 0:
                speed = F.denormalize(o[F.BALL_SPEED], *F.BALL_SPEED_RANGE) * self.lead_cycles
                return Dash(
                    100.0, towards(ball_x + speed * o[F.BALL_VELOCITY_COS], ball_y + speed * o[F.BALL_VELOCITY_SIN])
                )
            return Dash(100.0, math.degrees(ball_relative))
        goal_x = -GOAL_X
        to_ball_x, to_ball_y = ball_x - goal_x, ball_y
        length = max(1e-6, math.hypot(to_ball_x, to_ball_y))
        depth = min(self.max_depth, self.depth_fraction * length)
        target_x = goal_x + depth * to_ball_x / length
        target_y = min(max(depth * to_ball_y / length, -POST_Y), POST_Y)
        gap = math.hypot(target_x - x, target_y - y)
        if gap < 0.4:
            return Turn(math.degrees(ball_relative)) if abs(math.degrees(ball_relative)) > 10 else Dash(0.0, 0.0)
        return Dash(100.0 if gap > 1.0 else 40.0, towards(target_x, target_y))


class Defender(Policy):
    """Marks: the defender nearest the ball attacks it, the others cover the line between the ball
    and the goal."""

    name = "defender"
    #: ball speed per unit of kick power when trapping (kick_power_rate, less a typical position loss)
    trap_rate = 0.027 * 0.8

    def act(self, observation):
        view = View(observation, self.spec)
        if not view.ball_known:
            return Turn(60.0)
        me, ball = view.position, view.ball
        if view.kickable:
            # HFO counts a defender's possession of two cycles as a capture: trap the ball (a kick
            # against its velocity) instead of clearing it out of the half
            velocity = view.ball_velocity
            speed = _length(velocity)
            if speed < 0.05:
                return Turn(0.0)
            against = normalize_angle(math.degrees(math.atan2(-velocity[1], -velocity[0])) - view.body)
            return Kick(min(100.0, speed / self.trap_rate), against)
        mates = view.players("teammates")
        my_gap = _length(ball - me)
        nearest = all(_length(ball - m) > my_gap for m in mates)
        if nearest or my_gap < 4.0:
            if my_gap < 1.8:
                return Dash(100.0, view.direction_to(ball))
            return _face_then_dash(view, view.direction_to(ball + 2.0 * view.ball_velocity), tolerance=35.0)
        goal = np.array([-GOAL_X, 0.0])
        cover = goal + 0.6 * (ball - goal)
        return _face_then_dash(view, view.direction_to(cover), tolerance=45.0)


class RandomPolicy(Policy):
    """Uniformly random low-level commands (dash, turn, kick), seeded at every reset."""

    name = "random"

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self.rng = np.random.default_rng(seed)

    def act(self, observation):
        if not hasattr(self, "rng"):
            self.rng = np.random.default_rng()
        kind = int(self.rng.integers(0, 3))
        if kind == 0:
            return Dash(float(self.rng.uniform(-100, 100)), float(self.rng.uniform(-180, 180)))
        if kind == 1:
            return Turn(float(self.rng.uniform(-180, 180)))
        return Kick(float(self.rng.uniform(0, 100)), float(self.rng.uniform(-180, 180)))
