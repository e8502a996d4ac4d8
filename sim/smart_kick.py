"""librcsc's ``Body_SmartKick``: a kick sequence of up to three kicks that sends the ball at a point
with a wanted speed, and ``Body_HoldBall2008``, what it plays when no sequence gets the speed.

HFO's SHOOT (``Agent::doSmartKick``, HFO ``src/agent.cpp:869``), KICK_TO (``agent.cpp:283``), PASS
(``Force_Pass``, ``src/bhv_force_pass.cpp:74``) and the shot inside DRIBBLE (``Bhv_StrictCheckShoot``,
``src/chain_action/bhv_strict_check_shoot.cpp:111-131``) all kick through ``Body_SmartKick``. It
searches librcsc's ``KickTable`` (``rcsc/action/kick_table.cpp``): the ball may first be moved to one
or two of 35 places around the body (8, 12 and 15 directions at three distances), one cycle each,
so that the last kick, from a place with a better kick rate, gets the speed one kick from where the
ball lies cannot; each sequence is scored (``KickTable::evaluate``) and the first kick of the best
is played. The next cycle the behaviour is asked again and searches again from where the ball is.
When no sequence reaches the speed, ``Body_HoldBall2008`` keeps the ball: it pulls the ball to the
side away from the target, turns towards the opponent goal, keeps the ball in front, or moves it
away from opponents, whichever first is safe (``body_hold_ball2008.cpp:74-118``).

This module re-writes those rules (the sources are cited at each); what it reads is a ``Situation``:
the kicker's position, velocity and body direction, the ball's position and velocity, and the known
opponents (HFO uniform number, position, body direction), all in the kicker's team frame (attacking
x = +half length, where librcsc's world model also puts every agent). What differs from librcsc:
opponents are taken as standing (the feature vector gives no player velocities the high-level
controller keeps), every known opponent counts as seen this cycle, and librcsc's self-collision check
(``checkCollisionAfterRelease``, ``kick_table.cpp:862``), which compares a position with a velocity
vector and so flags nothing in HFO's half of the pitch, is left out.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from sim.actions import Action, Kick, Turn
from sim.geometry import PITCH
from sim.params import ServerParams
from sim.world import normalize_angle

# the kick table's layout (rcsc/action/kick_table.h:60-75)
STATE_DIVS = (8, 12, 15)  #: directions at the near, middle and far distances
DISTANCE_RATES = (0.3, 0.5, 0.7)  #: of the kickable margin (NEAR_SIDE_RATE, MID_RATE, FAR_SIDE_RATE)
DEST_DIR_DIVS = 72  #: one three-kick table every 5 degrees of the target's direction
MAX_TABLE_SIZE = 256
# the state and sequence flags (kick_table.h)
KICKABLE, TACKLABLE, NEXT_KICKABLE, NEXT_TACKLABLE = 0x01, 0x02, 0x04, 0x08
RELEASE_INTERFERE, MAYBE_RELEASE_INTERFERE, OUT_OF_PITCH, KICK_MISS_POSSIBILITY = 0x10, 0x20, 0x40, 0x80
#: ``Body_HoldBall2008::DEFAULT_SCORE``: a keep point no opponent threatens
HOLD_SAFE = 100.0


class Situation(NamedTuple):
    """What a kick decision reads, in the kicker's team frame (numpy pairs; angles in degrees)."""

    position: np.ndarray
    velocity: np.ndarray
    body: float
    ball: np.ndarray
    ball_velocity: np.ndarray
    ball_velocity_known: bool
    opponents: list  #: (HFO uniform number, position, body direction); the goalie's number is 1


class Sequence(NamedTuple):
    positions: list  #: where the ball is after each kick (the last: one cycle after the last kick)
    speed: float  #: the ball's speed after the last kick
    power: float  #: the last kick's power
    flag: int


def _length(v) -> float:
    return math.hypot(v[0], v[1])


def _with_length(v, length: float) -> np.ndarray:
    size = _length(v)
    return np.zeros(2) if size < 1e-12 else np.asarray(v, dtype=float) * (length / size)


def _polar(length: float, degrees: float) -> np.ndarray:
    r = math.radians(degrees)
    return np.array([length * math.cos(r), length * math.sin(r)])


def _angle(v) -> float:
    return math.degrees(math.atan2(v[1], v[0]))


def _rotate(v, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class Kicker:
    """``Body_SmartKick`` and ``Body_HoldBall2008`` on ``params`` (the default player type)."""

    def __init__(self, params: ServerParams | None = None):
        p = self.params = params or ServerParams()
        self.kickable_area = p.player_size + p.ball_size + p.kickable_margin
        self.catchable_area = math.hypot(p.catchable_area_l, p.catchable_area_w / 2)
        # KickTable::calc_near_dist / calc_mid_dist / calc_far_dist (kick_table.cpp:111-160)
        low, high = p.player_size + p.ball_size + 0.1, self.kickable_area - 0.2
        self.distances = [
            min(max(low, p.player_size + p.kickable_margin * rate + p.ball_size), high) for rate in DISTANCE_RATES
        ]
        # KickTable::createStateList (kick_table.cpp:566): (distance, body-relative direction, kick rate)
        self.states = [
            (d, -180.0 + 360.0 / divs * k, self.kick_rate(d, -180.0 + 360.0 / divs * k))
            for d, divs in zip(self.distances, STATE_DIVS, strict=True)
            for k in range(divs)
        ]
        #: one full dash's acceleration (the default type's effort_max is 1)
        self.max_dash_accel = p.max_power * p.dash_power_rate

    # -- rcssserver's kick ---------------------------------------------------------------------------
    def kick_rate(self, distance: float, dir_diff: float) -> float:
        """``PlayerType::kickRate`` (rcsc/common/player_type.cpp:687)."""
        p = self.params
        gap = distance - p.ball_size - p.player_size
        return p.kick_power_rate * (1.0 - 0.25 * abs(dir_diff) / 180.0 - 0.25 * gap / p.kickable_margin)

    def max_accel(self, rate: float) -> float:
        return min(rate * self.params.max_power, self.params.ball_accel_max)

    def max_velocity(self, angle: float, rate: float, ball_velocity) -> np.ndarray:
        """``KickTable::calc_max_velocity`` (kick_table.cpp:172): the fastest ball along ``angle``
        one kick of kick rate ``rate`` gives a ball moving at ``ball_velocity``, within
        ``ball_speed_max``; zero when the direction is out of reach."""
        top = self.params.ball_speed_max
        radius = self.max_accel(rate)
        unit = _polar(1.0, angle)
        along = float(unit @ ball_velocity)
        discriminant = along**2 - float(ball_velocity @ ball_velocity) + radius**2
        if discriminant < 0.0:
            return np.zeros(2)
        roots = [t for t in (along + math.sqrt(discriminant), along - math.sqrt(discriminant)) if t >= 0.0]
        if not roots:
            return np.zeros(2)
        if len(roots) == 1 or abs(roots[0] - roots[1]) < 1e-12:
            if roots[0] > top:
                inside = float(ball_velocity @ ball_velocity) <= radius**2
                return unit * top if inside else np.zeros(2)
            return unit * roots[0]
        longer, shorter = max(roots), min(roots)
        if longer > top:
            return np.zeros(2) if shorter > top else unit * top
        return unit * longer

    def kick_toward(self, s: Situation, point) -> Action:
        """The kick that puts the ball at ``point`` next cycle (``agent->doKick(accel.r() /
        kickRate, accel.th() - body)``)."""
        accel = np.asarray(point, dtype=float) - s.ball - s.ball_velocity
        rate = self.self_kick_rate(s)
        power = min(self.params.max_power, _length(accel) / rate) if rate > 0 else self.params.max_power
        return Kick(power, normalize_angle(_angle(accel) - s.body))

    def self_kick_rate(self, s: Situation) -> float:
        offset = s.ball - s.position
        return max(0.0, self.kick_rate(_length(offset), normalize_angle(_angle(offset) - s.body)))

    # -- Body_SmartKick ------------------------------------------------------------------------------
    def smart_kick(self, s: Situation, target, first_speed: float, allowable_speed: float, max_step: int = 3):
        """``Body_SmartKick::execute`` (rcsc/action/body_smart_kick.cpp:53-135): the first kick of
        the best sequence of ``KickTable::simulate`` when it reaches ``allowable_speed`` (the
        sequence, the command), else ``Body_HoldBall2008(false, target, target)`` (None, the
        command)."""
        if not s.ball_velocity_known:
            return None, self.stop_ball(s)
        target = np.asarray(target, dtype=float)
        speed = min(first_speed, self.params.ball_speed_max)
        threshold = min(max(0.0, allowable_speed), speed)
        best = self.simulate(s, target, speed, threshold, max(1, max_step))
        if best is not None and best.speed >= threshold:
            return best, self.kick_toward(s, best.positions[0])
        return None, self.hold_ball(s, target)

    def simulate(self, s: Situation, target, speed: float, allowable: float, max_step: int) -> Sequence | None:
        """``KickTable::simulate`` (kick_table.cpp:1948): the one-, two- and three-kick candidates,
        scored by ``evaluate``; the best (the first of equal scores), or None."""
        current, cache = self._state_cache(s)
        current_flag = current[3] | self._release_flag(s, target, speed, 1, current[1])
        for depth, states in enumerate(cache):
            for k, state in enumerate(states):
                flag = state[3] | self._release_flag(s, target, speed, depth + 2, state[1])
                states[k] = (*state[:3], flag)
        candidates: list[Sequence] = []
        rate = self.self_kick_rate(s)
        if max_step >= 1:
            self._one_step(s, target, speed, rate, current_flag, candidates)
        if max_step >= 2:
            self._two_step(s, target, speed, rate, current_flag, cache[0], candidates)
        if max_step >= 3:
            self._three_step(s, target, speed, rate, current_flag, cache, candidates)
        best, best_score = None, -math.inf
        for candidate in candidates:
            score = self._score(candidate, speed, allowable)
            if score > best_score:
                best, best_score = candidate, score
        return best

    def _state_cache(self, s: Situation):
        """``KickTable::createStateCache`` (kick_table.cpp:711): the ball's current state and the 35
        places around the body after one and two cycles of the kicker's inertia, each as
        (index, position, kick rate, flag) with ``checkInterfereAt``'s flags and OUT_OF_PITCH."""
        current = (-1, s.ball, self.self_kick_rate(s), self._interfere_at(s, s.ball))
        position, velocity = s.position.astype(float), s.velocity.astype(float)
        cache = []
        for _ in range(2):
            position = position + velocity
            velocity = velocity * self.params.player_decay
            states = []
            for index, (distance, direction, rate) in enumerate(self.states):
                place = position + _polar(distance, direction + s.body)
                flag = self._interfere_at(s, place)
                if abs(place[0]) > PITCH.half_length or abs(place[1]) > PITCH.half_width:
                    flag |= OUT_OF_PITCH
                states.append((index, place, rate, flag))
            cache.append(states)
        return current, cache

    def _in_their_box(self, point) -> bool:
        return point[0] > PITCH.penalty_box_x and abs(point[1]) < PITCH.penalty_box_half_width

    def _control_area(self, unum: int, where, point, extra_checks: bool = True) -> float:
        if unum == 1 and self._in_their_box(where) and self._in_their_box(point):
            return self.catchable_area
        return self.kickable_area

    def _tackle_failure(self, offset) -> float:
        """rcssserver's tackle failure term for a ball at ``offset`` in the player's body frame."""
        p = self.params
        reach = p.tackle_dist if offset[0] > 0.0 else p.tackle_back_dist
        if reach <= 1e-5:
            return math.inf
        return (abs(offset[0]) / reach) ** p.tackle_exponent + (abs(offset[1]) / p.tackle_width) ** p.tackle_exponent

    def _near_opponents(self, s: Situation, radius: float):
        return [o for o in s.opponents if _length(o[1] - s.ball) <= radius]

    def _interfere_at(self, s: Situation, point) -> int:
        """``KickTable::checkInterfereAt`` (kick_table.cpp:957): can an opponent within 10 m of the
        ball take it at ``point`` (KICKABLE), tackle it (TACKLABLE), or do either after one dash
        (NEXT_KICKABLE, NEXT_TACKLABLE)?"""
        p, flag = self.params, 0
        for unum, where, body in sorted(self._near_opponents(s, 10.0), key=lambda o: _length(o[1] - s.ball)):
            control = self._control_area(unum, where, point)
            if _length(where - point) < control + 0.15:
                return flag | KICKABLE
            offset = _rotate(point - where, -body)
            failure = self._tackle_failure(offset)
            if failure < 1.0 and 1.0 - failure > 0.7:
                flag |= TACKLABLE
            accel = self.max_dash_accel
            if abs(offset[1]) < control and (
                abs(offset[0]) < accel
                or _length(offset + (accel, 0.0)) < control
                or _length(offset - (accel, 0.0)) < control
            ):
                flag |= NEXT_KICKABLE
            elif abs(offset[1]) < p.tackle_width * 0.7 and offset[0] > 0.0 and offset[0] - accel < p.tackle_dist - 0.3:
                flag |= NEXT_TACKLABLE
        return flag

    def _release_flag(self, s: Situation, target, speed: float, cycle: int, place) -> int:
        """``KickTable::checkInterfereAfterRelease`` (kick_table.cpp:1137): the ball kicked from
        ``place`` towards ``target`` at ``speed``, one cycle on: within an opponent's control area
        (RELEASE_INTERFERE), or tackled or reached after a dash (MAYBE_RELEASE_INTERFERE)."""
        p, flag = self.params, 0
        ball = place + _with_length(target - place, speed)
        for unum, where, body in self._near_opponents(s, 10.0):
            control = self._control_area(unum, where, ball) + 0.1
            if _length(ball - where) < control:
                flag |= RELEASE_INTERFERE
                continue
            offset = _rotate(ball - where, -body)
            failure = self._tackle_failure(offset)
            if failure < 1.0 and 1.0 - failure > 0.8:
                flag |= MAYBE_RELEASE_INTERFERE
            accel = self.max_dash_accel * 0.8
            if abs(offset[1]) < control - 0.1 and (
                abs(offset[0]) < accel
                or _length(offset + (accel, 0.0)) < control - 0.25
                or _length(offset - (accel, 0.0)) < control - 0.25
            ):
                flag |= MAYBE_RELEASE_INTERFERE
            elif abs(offset[1]) < p.tackle_width * 0.7 and offset[0] - accel < p.tackle_dist - 0.5:
                flag |= MAYBE_RELEASE_INTERFERE
        return flag

    def _miss_flag(self, s: Situation, accel: float, move: float, rate: float, distance: float) -> int:
        """The kick-miss check of ``simulateTwoStep`` / ``simulateThreeStep`` (kick_table.cpp:
        1452-1475): the noise of the player's move, the ball's and the kick's may put the ball
        outside the kickable area at the next place."""
        p = self.params
        offset = s.ball - s.position
        dir_rate = abs(normalize_angle(_angle(offset) - s.body)) / 180.0
        dist_rate = (_length(offset) - p.player_size - p.ball_size) / p.kickable_margin
        pos_rate = 0.5 + 0.25 * (dir_rate + dist_rate)
        speed_rate = 0.5 + 0.5 * (_length(s.ball_velocity) / (p.ball_speed_max * p.ball_decay))
        power = accel / rate if rate > 0 else p.max_power
        noise = _length(s.velocity) * p.player_rand + move * p.ball_rand
        noise += p.kick_rand * (power / p.max_power) * (pos_rate + speed_rate)
        return KICK_MISS_POSSIBILITY if noise > self.kickable_area - distance - 0.05 else 0

    def _one_step(self, s, target, speed, rate, current_flag, candidates) -> None:
        """``KickTable::simulateOneStep`` (kick_table.cpp:1318)."""
        if current_flag & RELEASE_INTERFERE:
            return
        wanted = _with_length(target - s.ball, speed)
        accel = wanted - s.ball_velocity
        if _length(accel) > self.max_accel(rate):
            wanted = self.max_velocity(_angle(wanted), rate, s.ball_velocity)
            accel = wanted - s.ball_velocity
        power = _length(accel) / rate if rate > 0 else math.inf
        candidates.append(Sequence([s.ball + wanted], _length(wanted), power, current_flag))

    def _two_step(self, s, target, speed, rate, current_flag, states, candidates) -> None:
        """``KickTable::simulateTwoStep`` (kick_table.cpp:1390): the ball moved to one place, then
        kicked from there; of the places whose kick falls short, the fastest is a candidate too."""
        p = self.params
        partial, partial_speed = None, 0.0
        for _, place, place_rate, flag in states:
            if flag & (OUT_OF_PITCH | KICKABLE):
                continue
            if flag & RELEASE_INTERFERE:
                break
            wanted = _with_length(target - place, speed)
            move = place - s.ball
            accel = _length(move - s.ball_velocity)
            if accel > self.max_accel(rate):
                continue
            miss = self._miss_flag(s, accel, _length(move), rate, _length(place - s.position - s.velocity))
            arriving = move * p.ball_decay
            if _length(wanted - arriving) > self.max_accel(place_rate):
                fastest = self.max_velocity(_angle(wanted), place_rate, arriving)
                if _length(fastest) > partial_speed:
                    partial_speed = _length(fastest)
                    merged = (current_flag & ~RELEASE_INTERFERE) | flag
                    power = _length(fastest - arriving) / place_rate
                    partial = Sequence([place, place + fastest], partial_speed, power, merged)
                continue
            merged = (current_flag & ~RELEASE_INTERFERE) | flag | miss
            power = _length(wanted - arriving) / place_rate
            candidates.append(Sequence([place, place + wanted], speed, power, merged))
        if partial is not None:
            candidates.append(partial)

    def _three_step(self, s, target, speed, rate, current_flag, cache, candidates) -> None:
        """``KickTable::simulateThreeStep`` (kick_table.cpp:1579): the 256 place pairs of the table
        for the target's direction relative to the body (fastest first), until 11 reach the speed."""
        p = self.params
        relative = normalize_angle(_angle(target - s.position) - s.body) + 180.0
        index = int(round(DEST_DIR_DIVS * relative / 360.0)) % DEST_DIR_DIVS
        partial, partial_speed, found = None, 0.0, 0
        for origin, dest in three_step_table(self.params, index):
            if found > 10:
                break
            _, first, first_rate, first_flag = cache[0][origin]
            _, second, second_rate, second_flag = cache[1][dest]
            if (first_flag | second_flag) & (OUT_OF_PITCH | KICKABLE):
                continue
            if second_flag & RELEASE_INTERFERE:
                break
            wanted = _with_length(target - second, speed)
            move1 = first - s.ball
            accel = _length(move1 - s.ball_velocity)
            if accel > self.max_accel(rate):
                continue
            miss = self._miss_flag(s, accel, _length(move1), rate, _length(first - s.position - s.velocity))
            arriving1 = move1 * p.ball_decay
            move2 = second - first
            if _length(move2 - arriving1) > self.max_accel(first_rate):
                continue
            arriving2 = move2 * p.ball_decay
            merged = (current_flag & ~RELEASE_INTERFERE) | (first_flag & ~RELEASE_INTERFERE) | second_flag
            if _length(wanted - arriving2) > self.max_accel(second_rate):
                if found == 0:
                    fastest = self.max_velocity(_angle(wanted), second_rate, arriving2)
                    if _length(fastest) > partial_speed:
                        partial_speed = _length(fastest)
                        power = _length(fastest - arriving2) / second_rate
                        partial = Sequence([first, second, second + fastest], partial_speed, power, merged)
                continue
            power = _length(wanted - arriving2) / second_rate
            candidates.append(Sequence([first, second, second + wanted], speed, power, merged | miss))
            found += 1
        if partial is not None:
            candidates.append(partial)

    def _score(self, c: Sequence, speed: float, allowable: float) -> float:
        """``KickTable::evaluate`` (kick_table.cpp:1845)."""
        kicks, power_max = len(c.positions), self.params.max_power
        score = 1000.0
        if c.speed < speed:
            if kicks > 1 or c.speed < allowable:
                score = -10000.0 - (speed - c.speed) * 100000.0
            else:
                score -= 50.0
        for bit, penalty in ((TACKLABLE, 500.0), (NEXT_TACKLABLE, 300.0), (NEXT_KICKABLE, 600.0)):
            if c.flag & bit:
                score -= penalty
        if c.flag & MAYBE_RELEASE_INTERFERE:
            score -= 250.0 if kicks == 1 else 200.0
        score -= {3: 200.0, 2: 50.0}.get(kicks, 0.0)
        if kicks > 1:
            if c.power > power_max * 0.94:
                score -= 75.0
            elif c.power > power_max * 0.9:
                score -= 25.0
        score -= c.power * 0.5
        if c.flag & KICK_MISS_POSSIBILITY:
            score -= 30.0
        return score

    # -- Body_HoldBall2008 ---------------------------------------------------------------------------
    def hold_ball(self, s: Situation, kick_target) -> Action:
        """``Body_HoldBall2008(false, target, target)::execute`` (body_hold_ball2008.cpp:74):
        ``keepReverse``, ``turnToPoint``, ``keepFront``, ``avoidOpponent``, the first that plays,
        else ``Body_StopBall``."""
        if not s.ball_velocity_known:
            return self.stop_ball(s)
        for rule in (self._keep_reverse, self._turn_to_point, self._keep_front, self._avoid_opponent):
            command = rule(s, kick_target)
            if command is not None:
                return command
        return self.stop_ball(s)

    def _inside(self, point) -> bool:
        return abs(point[0]) < PITCH.half_length - 0.2 and abs(point[1]) < PITCH.half_width - 0.2

    def _noise_rates(self, s: Situation) -> float:
        p = self.params
        offset = s.ball - s.position
        dir_rate = abs(normalize_angle(_angle(offset) - s.body)) / 180.0
        dist_rate = (_length(offset) - p.player_size - p.ball_size) / p.kickable_margin
        speed_rate = 0.5 + 0.5 * (_length(s.ball_velocity) / (p.ball_speed_max * p.ball_decay))
        return 0.5 + 0.25 * (dir_rate + dist_rate) + speed_rate

    def _keep_reverse(self, s: Situation, kick_target) -> Action | None:
        """``keepReverse`` (body_hold_ball2008.cpp:812): the ball to the side of the body away from
        the kick target, as far out as is safe (0.875 m down to 0.585 m by 0.05)."""
        p = self.params
        inertia = s.position + s.velocity
        keep_angle = _angle(inertia - kick_target)
        dir_diff = abs(normalize_angle(keep_angle - s.body))
        rate = self.self_kick_rate(s)
        rates = self._noise_rates(s)
        keep = p.player_size + p.kickable_margin * 0.7 + p.ball_size
        while keep > p.player_size + p.ball_size + 0.2:
            point = inertia + _polar(keep, keep_angle)
            distance, keep = keep, keep - 0.05
            if not self._inside(point):
                continue
            move = point - s.ball
            accel = move - s.ball_velocity
            power = _length(accel) / rate if rate > 0 else math.inf
            if power > p.max_power:
                continue
            noise = _length(s.velocity) * p.player_rand + _length(move) * p.ball_rand
            noise += p.kick_rand * (power / p.max_power) * rates
            if noise > self.kickable_area - distance - 0.1:
                continue
            if _length(move) * p.ball_decay > self.kick_rate(distance, dir_diff) * p.max_power:
                continue
            if self.keep_score(s, point) >= HOLD_SAFE:
                return Kick(power, normalize_angle(_angle(accel) - s.body))
        return None

    def _turn_to_point(self, s: Situation, kick_target) -> Action | None:
        """``turnToPoint`` (body_hold_ball2008.cpp:926): while the ball stays kickable and safe
        next cycle, turn the body towards (half length - 5, 0)."""
        p = self.params
        ball_next = s.ball + s.ball_velocity
        if not self._inside(ball_next):
            return None
        me_next = s.position + s.velocity
        margin = self.kickable_area - _length(s.velocity) * p.player_rand - _length(s.ball_velocity) * p.ball_rand
        if _length(ball_next - me_next) > margin - 0.15:
            return None
        inertia = s.position + s.velocity / (1.0 - p.player_decay)  # inertiaFinalPoint
        face = np.array([PITCH.half_length - 5.0, 0.0])
        turn = normalize_angle(_angle(face - inertia) - s.body)
        if abs(turn) < 5.0 or self.keep_score(s, ball_next) < HOLD_SAFE:
            return None
        return Turn(turn)

    def _keep_front(self, s: Situation, kick_target) -> Action | None:
        """``keepFront`` (body_hold_ball2008.cpp:743): the ball just in front of the body."""
        p = self.params
        point = s.position + s.velocity + _polar(p.player_size + p.ball_size + 0.05, s.body)
        if not self._inside(point):
            return None
        accel = point - s.ball - s.ball_velocity
        rate = self.self_kick_rate(s)
        power = _length(accel) / rate if rate > 0 else math.inf
        if power > p.max_power or self.keep_score(s, point) < HOLD_SAFE:
            return None
        return Kick(power, normalize_angle(_angle(accel) - s.body))

    def _avoid_opponent(self, s: Situation, kick_target) -> Action | None:
        """``avoidOpponent`` (body_hold_ball2008.cpp:126): of the keep points in 20 directions at
        0.4, 0.6 and 0.8 of the kickable margin (``createKeepPoints``: reachable with one kick, the
        kick noise inside the area, kickable from there), the best by ``evaluateKeepPoints``."""
        p = self.params
        me_next = s.position + s.velocity
        rate = self.self_kick_rate(s)
        rates = self._noise_rates(s)
        best, best_score = None, -math.inf
        for k in range(20):
            angle = -180.0 + 18.0 * k
            dir_diff = abs(normalize_angle(angle - s.body))
            for share, check_noise in ((0.4, False), (0.6, True), (0.8, True)):
                distance = p.player_size + p.ball_size + p.kickable_margin * share
                point = me_next + _polar(distance, angle)
                if not self._inside(point):
                    continue
                move = point - s.ball
                accel = _length(move - s.ball_velocity)
                if rate <= 0 or accel >= p.max_power * rate:
                    continue
                if check_noise:
                    noise = _length(s.velocity) * p.player_rand + _length(move) * p.ball_rand
                    noise += p.kick_rand * (accel / rate / p.max_power) * rates
                    if noise * 0.95 >= self.kickable_area - distance - 0.1:
                        continue
                point_rate = self.kick_rate(distance, dir_diff)
                if _length(move) * p.ball_decay >= p.max_power * point_rate:
                    continue
                score = self.keep_score(s, point)
                score += _length(point - s.ball) if score < HOLD_SAFE else point_rate * 1000.0
                if score > best_score:
                    best, best_score = point, score
        if best is None:
            return None
        return self.kick_toward(s, best)

    def keep_score(self, s: Situation, point) -> float:
        """``evaluateKeepPoint`` (body_hold_ball2008.cpp:534): ``HOLD_SAFE`` less a penalty for each
        opponent within 4.05 m of the ball that could take, tackle or run at the ball at ``point``,
        scaled down for a point the kicker will hardly control."""
        p = self.params
        consider = p.tackle_dist + p.player_speed_max + 1.0
        score = HOLD_SAFE
        me_next = s.position + s.velocity
        for unum, where, body in sorted(self._near_opponents(s, consider), key=lambda o: _length(o[1] - s.ball)):
            control = self._control_area(unum, where, point)
            distance = _length(where - point)
            if distance < control * 0.5:
                score -= 100.0
            elif distance < control + 0.1:
                score -= 50.0
            elif distance < p.tackle_dist - 0.2:
                score -= 25.0
            heading = _polar(1.0, body)
            line = abs(heading[0] * (point[1] - where[1]) - heading[1] * (point[0] - where[0]))
            if line < control:
                score -= 20.0 if line < control * 0.8 else 10.0
            offset = _rotate(point - where, -body)
            failure = self._tackle_failure(offset)
            if failure < 1.0 and 1.0 - failure > 0.7:
                score -= 30.0
            accel = self.max_dash_accel
            if (
                abs(offset[1]) < control
                and offset[0] > 0.0
                and (abs(offset[0]) < accel or _length(offset - (accel, 0.0)) < control + 0.1)
            ):
                score -= 20.0
            elif abs(offset[1]) < p.tackle_width * 0.7 and offset[0] > 0.0 and offset[0] - accel < p.tackle_dist - 0.25:
                score -= 10.0
        if _length(point - s.ball) > self.kickable_area * 1.6:
            threshold = self.kickable_area - 0.4
            score *= 1.0 - 0.5 * max(0.0, (_length(me_next - point) - threshold) / 0.4)
        return score

    def stop_ball(self, s: Situation) -> Action:
        """``Body_StopBall`` (rcsc/action/body_stop_ball.cpp): the kick that stops the ball where it
        will be, kept between the body and the kickable area's edge (a turn by 0 when nothing needs
        doing)."""
        p = self.params
        rate = self.self_kick_rate(s)
        relative = s.ball - s.position
        if not s.ball_velocity_known:
            accel = s.velocity - relative
            return Kick(
                min(0.5 * _length(accel) / max(rate, 1e-9), p.max_power), normalize_angle(_angle(accel) - s.body)
            )
        target = min(max(_length(relative), p.player_size + p.ball_size + 0.1), self.kickable_area - 0.1)
        accel = s.velocity + _with_length(relative, target) - relative - s.ball_velocity
        size = _length(accel)
        if size < 0.02:
            return Turn(0.0)
        most = p.max_power * rate
        angle = _angle(accel)
        if most <= size:
            back = s.velocity - relative - s.ball_velocity
            size = min(most, _length(back) - (p.player_size + p.kickable_margin * 0.4))
            angle = _angle(back)
            if size < 0.0:
                size, angle = min(-size, most), angle - 180.0
        return Kick(min(size / max(rate, 1e-9), p.max_power), normalize_angle(angle - s.body))


@lru_cache(maxsize=4)
def _tables(params: ServerParams) -> list[list[tuple[int, int]]]:
    kicker = Kicker(params)
    relative = np.array([_polar(d, a) for d, a, _ in kicker.states])
    rates = np.array([rate for _, _, rate in kicker.states])
    n = len(relative)
    origin, dest = np.divmod(np.arange(n * n), n)
    move = relative[dest] - relative[origin]
    radius = np.minimum(rates[dest] * params.max_power, params.ball_accel_max)
    top = params.ball_speed_max
    tables = []
    for i in range(DEST_DIR_DIVS):
        # calc_max_velocity for every pair at once (``Kicker.max_velocity``, vectorised)
        unit = _polar(1.0, -180.0 + 360.0 / DEST_DIR_DIVS * i)
        along = move @ unit
        moved2 = np.einsum("ij,ij->i", move, move)
        discriminant = along**2 - moved2 + radius**2
        root = np.sqrt(np.maximum(discriminant, 0.0))
        longer, shorter = along + root, along - root
        speed = np.where(longer > top, np.where((shorter > top) & (shorter >= 0.0), 0.0, top), longer)
        speed = np.where((discriminant < 0.0) | (longer < 0.0), 0.0, speed)
        fastest = speed[:, None] * unit
        power = np.hypot(*(fastest - move).T) / rates[dest]
        order = np.lexsort((dest, origin, power, -speed))[:MAX_TABLE_SIZE]  # TableCmp (kick_table.cpp:67)
        tables.append([(int(origin[k]), int(dest[k])) for k in order])
    return tables


def three_step_table(params: ServerParams, index: int) -> list[tuple[int, int]]:
    """``KickTable::createTable`` (kick_table.cpp:636) for the target direction ``-180 + 5 index``
    degrees from the body: every (first place, second place) pair by the fastest ball a kick from the
    second place gives along that direction, fastest first (then the least power), the first 256.
    Made once per parameter set (about a second)."""
    return _tables(params)[index]


__all__ = ["Kicker", "Sequence", "Situation", "three_step_table"]
