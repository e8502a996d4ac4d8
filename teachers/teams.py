"""Hand-coded teams for full matches (``sim.match_game``): a formation team and a weaker and a
stronger variant, so that a league has a ladder.

Every player decides from its own ``PlayerView`` (what it believes, in its team's frame: own goal
at x = -52.5): the positions of a 4-4-2 formation shifted with the ball; the player of its team it
believes nearest the ball goes for it; with the ball it shoots when near the goal, passes to an open
teammate ahead (nobody believed within a few metres of the pass's path) or dribbles; set plays are
taken with a pass or a shot (a second touch after dashing would be a free-kick fault); the goalie
keeps between the ball and its goal, catches in its area and clears. Before a kick-off each player
``move``s to its kick-off place. Variants (``TEAMS``):

- ``formation``: the above;
- ``formation-weak``: no passes, slower (dashes at 70), goes for the ball only within 20 m;
- ``formation-strong``: presses with the two players nearest the ball;
- ``chasers``: every field player runs for the ball and kicks it at the goal.
"""

from __future__ import annotations

import math

import numpy as np

from sim.actions import NOOP, Action, Catch, Dash, Kick, Turn
from sim.match import PlayMode
from sim.match_game import KICK_OFF, Move, PlayerView
from sim.params import ServerParams

M = PlayMode
GOAL = np.array([52.5, 0.0])
OWN_GOAL = np.array([-52.5, 0.0])

#: a 4-4-2 in the team's frame: the goalie, four defenders, four midfielders, two forwards
FORMATION = np.array(
    [
        (-50.0, 0.0),
        (-36.0, -20.0),
        (-38.0, -7.0),
        (-38.0, 7.0),
        (-36.0, 20.0),
        (-18.0, -22.0),
        (-20.0, -7.0),
        (-20.0, 7.0),
        (-18.0, 22.0),
        (-4.0, -8.0),
        (-4.0, 8.0),
    ]
)
_PARAMS = ServerParams()
_KICK_RATE = _PARAMS.kick_power_rate
_MARGIN = _PARAMS.kickable_margin
_SIZES = _PARAMS.player_size + _PARAMS.ball_size
#: a believed distance to the ball at which a kick surely reaches it (the belief's error kept clear of the edge)
_SURE_REACH = _SIZES + _MARGIN - 0.15
_STOPPED = {M.BEFORE_KICK_OFF, M.AFTER_GOAL_L, M.AFTER_GOAL_R}
_PLAY_ON, _BEFORE_KICK_OFF = M.PLAY_ON, M.BEFORE_KICK_OFF
# the decisions below work on floats, not on numpy's 2-vectors (a small array's every operation costs
# more than the arithmetic): a view's arrays read with ``tolist``, each sum and product the one numpy
# made elementwise, so the results are the same to the bit (tests/test_match_speed.py)
_FORMATION = FORMATION.tolist()
_KICK_OFF = KICK_OFF.tolist()


def _xy(point) -> tuple[float, float]:
    """A point or vector as two floats (an array of two, a tuple, a list)."""
    return float(point[0]), float(point[1])


def _relative(angle: float, body: float) -> float:
    return (angle - body + 180.0) % 360.0 - 180.0


def go_to(view: PlayerView, target, power: float = 100.0, tolerance: float = 1.0) -> Action | None:
    """Turn towards ``target``, then dash; None when already within ``tolerance``."""
    tx, ty = _xy(target)
    px, py = view.position.tolist()
    return _go_to(view, tx - px, ty - py, power, tolerance)


def _go_to(view: PlayerView, dx: float, dy: float, power: float, tolerance: float) -> Action | None:
    distance = math.hypot(dx, dy)
    if distance < tolerance:
        return None
    turn = _relative(math.degrees(math.atan2(dy, dx)), view.body)
    if abs(turn) > max(8.0, math.degrees(math.atan2(1.0, distance))):
        return turn_by(view, turn)
    return Dash(power if distance > 3.0 else min(power, 30.0 + 20.0 * distance))


def turn_by(view: PlayerView, angle: float) -> Action:
    """A turn by ``angle`` degrees: rcssserver divides the moment by ``1 + inertia_moment * speed``."""
    vx, vy = view.velocity.tolist()
    speed = math.hypot(vx, vy)
    return Turn(max(-180.0, min(180.0, angle * (1.0 + _PARAMS.inertia_moment * speed))))


def face(view: PlayerView, point, tolerance: float = 30.0) -> Action | None:
    """Turn to face ``point`` when more than ``tolerance`` degrees off."""
    tx, ty = _xy(point)
    px, py = view.position.tolist()
    return _face(view, tx - px, ty - py, tolerance)


def _face(view: PlayerView, dx: float, dy: float, tolerance: float) -> Action | None:
    turn = _relative(math.degrees(math.atan2(dy, dx)), view.body)
    return turn_by(view, turn) if abs(turn) > tolerance else None


def kick_to(view: PlayerView, target, speed: float) -> Action:
    """A kick that sends the ball towards ``target`` at about ``speed`` m/cycle (rcssserver's
    kick: the power times ``kick_power_rate``, less for a ball behind or far from the body)."""
    bx, by = view.ball.tolist()
    tx, ty = _xy(target)
    wx, wy = tx - bx, ty - by
    scale = speed / max(math.hypot(wx, wy), 1e-9)
    wx, wy = wx * scale, wy * scale
    if view.ball_velocity is not None:
        vx, vy = view.ball_velocity.tolist()
        push_x, push_y = wx - vx, wy - vy
    else:
        push_x, push_y = wx - 0.0, wy - 0.0
    px, py = view.position.tolist()
    ox, oy = bx - px, by - py
    gap = max(math.hypot(ox, oy) - _SIZES, 0.0)
    behind = abs(_relative(math.degrees(math.atan2(oy, ox)), view.body))
    rate = _KICK_RATE * (1.0 - 0.25 * behind / 180.0 - 0.25 * gap / _MARGIN)
    power = min(100.0, math.hypot(push_x, push_y) / max(rate, 1e-6))
    return Kick(power, _relative(math.degrees(math.atan2(push_y, push_x)), view.body))


class FormationTeam:
    """The formation team (the module's doc); ``weak`` and ``strong`` make the variants."""

    def __init__(self, name: str = "formation", *, passes: bool = True, power: float = 100.0, chase_range=None):
        self.name = name
        self.passes = passes
        self.power = power
        self.chase_range = chase_range
        self.pressers = 1
        self.far_post = False
        self.lead = 0.0
        self.side = 1

    def reset(self, side: int, players: int, seed: int) -> None:
        self.side = side
        self.players = players

    # -- the team's cycle: each player from its own view -------------------------------------------
    def act(self, views: list[PlayerView]) -> list:
        return [self.decide(view) or NOOP for view in views]

    def row(self, index: int) -> int:
        """The formation's row a player takes: its index, but in a team of fewer than ten the last
        player is the forward who takes the kick-off (row 9)."""
        players = getattr(self, "players", 11)
        if players < 10 and index == players - 1 and index > 0:
            return 9
        return min(index, len(FORMATION) - 1)

    def decide(self, view: PlayerView):
        k = self.row(view.index)
        px, py = view.position.tolist()
        if view.mode in _STOPPED:
            x, y = _KICK_OFF[k]
            if not view.kicks_off and k >= 9:  # the other side's kick-off: out of the centre circle
                x = min(x, -10.0)
            if math.hypot(x - px, y - py) > 0.5:
                return Move(x, y)
            return _face(view, (px + 1.0) - px, (py + 0.0) - py, 10.0)
        if view.ball is None:
            return Turn(60.0)  # look for it
        if view.goalie:
            return self.goalie(view)
        bx, by = view.ball.tolist()
        if view.kickable and view.ours is not False:
            if math.hypot(bx - px, by - py) < _SURE_REACH:
                return self.with_ball(view)
            return _go_to(view, bx - px, by - py, 40.0, 0.4) or self.with_ball(view)
        if view.ours is not False and self.chases(view):
            return self.intercept(view)
        return self.position(view, k) or _face(view, bx - px, by - py, 30.0)

    def chases(self, view: PlayerView) -> bool:
        bx, by = view.ball.tolist()
        px, py = view.position.tolist()
        mine = math.hypot(bx - px, by - py)
        if self.chase_range is not None and mine > self.chase_range:
            return False
        limit = mine - 0.5
        nearer = 0
        if limit > 0.0:  # else nobody is nearer (a distance is never negative)
            square = limit * limit
            low, high = square * (1.0 - 1e-12), square * (1.0 + 1e-12)
            for index, (x, y) in zip(view.teammate_ids.tolist(), view.teammates.tolist(), strict=True):
                if index == 0:
                    continue  # the goalie does not chase
                dx, dy = x - bx, y - by
                d2 = dx * dx + dy * dy
                # the squares decide unless within rounding of the limit; there numpy's hypot does
                if d2 < low or (d2 <= high and float(np.hypot(dx, dy)) < limit):
                    nearer += 1
                    if nearer >= self.pressers:
                        return False
        return nearer < self.pressers

    def intercept(self, view: PlayerView):
        bx, by = view.ball.tolist()
        px, py = view.position.tolist()
        vx, vy = view.ball_velocity.tolist() if view.ball_velocity is not None else (0.0, 0.0)
        distance = math.hypot(bx - px, by - py)
        lead = min(distance / 1.0, 10.0)
        reach = 1.0 - 0.94**lead
        tx, ty = bx + vx * reach / 0.06, by + vy * reach / 0.06
        return _go_to(view, tx - px, ty - py, self.power, 0.5) or _face(view, bx - px, by - py, 10.0)

    def position(self, view: PlayerView, k: int):
        bx, by = view.ball.tolist()
        px, py = view.position.tolist()
        x, y = _FORMATION[k]
        x = min(max(x + 0.5 * (bx + 10.0), -48.0), 40.0)
        y = min(max(0.8 * y + 0.35 * by, -32.0), 32.0)
        return _go_to(view, x - px, y - py, 0.6 * self.power, 2.0)

    def with_ball(self, view: PlayerView):
        me = view.position
        to_goal = GOAL - me
        set_play = view.mode != _PLAY_ON
        if math.hypot(*to_goal) < 25.0:
            return kick_to(view, self.shot_target(view), 3.0)
        if self.passes or set_play:
            target = self.pass_target(view, forward=not set_play)
            if target is not None:
                distance = math.hypot(*(target - view.ball))
                return kick_to(view, target, min(2.7, 0.9 + 0.065 * distance))
        if set_play:
            return kick_to(view, GOAL, 2.5)
        ahead = me + np.array([8.0, -0.15 * me[1]])
        return kick_to(view, ahead, 0.9)

    def shot_target(self, view: PlayerView) -> np.ndarray:
        if self.far_post:
            goalies = view.opponents[view.opponent_ids == 0]
            if len(goalies):
                return np.array([52.5, -5.5 if goalies[0][1] > 0 else 5.5])
        return np.array([52.5, 4.0 if view.position[1] < 0 else -4.0])

    def pass_target(self, view: PlayerView, forward: bool = True) -> np.ndarray | None:
        me, best, best_x = view.position, None, -math.inf
        for index, place in zip(view.teammate_ids.tolist(), view.teammates, strict=True):
            if index == 0:
                continue
            distance = math.hypot(place[0] - me[0], place[1] - me[1])
            if not 5.0 < distance < 30.0 or (forward and place[0] < me[0] - 3.0):
                continue
            if self._blocked(me, place, view.opponents):
                continue
            if place[0] > best_x:
                best, best_x = place, place[0]
        if best is None:
            return None
        return best + np.array([self.lead, 0.0])

    @staticmethod
    def _blocked(start, end, others, width: float = 2.5) -> bool:
        """Whether any of ``others`` stands near the path from ``start`` to ``end``."""
        if not len(others):
            return False
        path = end - start
        length = max(math.hypot(path[0], path[1]), 1e-9)
        rel = others - start
        along = rel @ path / length
        across = np.abs(path[0] * rel[:, 1] - path[1] * rel[:, 0]) / length
        return bool(np.any((along >= 0.0) & (along <= length) & (across < width + 0.1 * along)))

    def goalie(self, view: PlayerView):
        ball, me = view.ball, view.position
        if view.holding:
            target = self.pass_target(view, forward=True)
            return kick_to(view, target if target is not None else np.array([0.0, 25.0 * np.sign(me[1] or 1)]), 2.7)
        if view.kickable:
            return kick_to(view, np.array([0.0, 30.0 if ball[1] >= 0 else -30.0]), 3.0)
        bx, by = _xy(ball)
        px, py = _xy(me)
        ox, oy = bx - px, by - py
        distance = math.hypot(ox, oy)
        in_box = bx < -36.0 and abs(by) < 20.0
        if in_box and distance < 1.8 and view.mode == _PLAY_ON:
            return Catch(_relative(math.degrees(math.atan2(oy, ox)), view.body))
        if in_box and distance < 8.0 and view.ours is not False:
            return self.intercept(view)
        lx, ly = bx - -52.5, by - 0.0  # from the middle of its goal line
        scale = 2.0 / max(math.hypot(lx, ly), 1e-9)
        x, y = max(-52.5 + lx * scale, -51.5), 0.0 + ly * scale
        return _go_to(view, x - px, y - py, 60.0, 0.7) or _face(view, ox, oy, 30.0)


def weak() -> FormationTeam:
    return FormationTeam("formation-weak", passes=False, power=70.0, chase_range=20.0)


def strong() -> FormationTeam:
    """The formation team pressing with its two nearest players. (Aiming at the far post and leading
    the passes were tried too: against ``formation`` they did not help, and leading the passes lost
    more than it won, so they are left to ``far_post`` and ``lead`` for other teams to use.)"""
    team = FormationTeam("formation-strong")
    team.pressers = 2
    return team


class Chasers(FormationTeam):
    """Kick-and-rush: every field player runs for the ball it believes in and kicks it at the goal;
    only the goalie keeps its place (the ladder's bottom rung)."""

    def __init__(self):
        super().__init__("chasers", passes=False)

    def chases(self, view: PlayerView) -> bool:
        return True

    def with_ball(self, view: PlayerView):
        return kick_to(view, GOAL, 2.5)


#: the team names every command takes
TEAMS = {"formation": FormationTeam, "formation-weak": weak, "formation-strong": strong, "chasers": Chasers}


def make_team(name: str):
    try:
        return TEAMS[name]()
    except KeyError:
        raise ValueError(f"unknown team {name!r}; teams: {', '.join(TEAMS)}") from None


__all__ = [
    "FORMATION",
    "KICK_OFF",
    "TEAMS",
    "Chasers",
    "FormationTeam",
    "go_to",
    "kick_to",
    "make_team",
    "strong",
    "weak",
]
