"""What each player perceives, and the HFO feature vectors computed from it.

Sensing model: what HFO's agents see, rcssserver's visual sender and librcsc's world model rewritten
(docs/FIDELITY.md, "Features" and "The noisy setting", names each rule's source):

- Each cycle a player's memories move on (position += velocity, velocity decayed), then it turns its
  neck as HFO's agent does (librcsc's Neck_TurnToBallOrScan: the ball 10 degrees inside an edge of
  the cone, unless the ball was seen in the last look or is out of the neck's reach; then, and
  without a valid ball, Neck_ScanField: the directions least recently looked at, by librcsc's
  direction counts), then looks if rcssserver sends it a see message this cycle: every 2, 4 or 8
  ticks of the visual sender (37.5 ms, 2 or 3 a cycle) for a narrow (45 degree), normal (90) or
  wide (180) view, chosen after each cycle by HFO's View_Tactical rules from what the player knows.
- A look shows the ball and the players inside the cone around body + neck, and anything within
  ``visible_distance`` all round (position only). Distances are quantised as rcssserver does
  (``d' = q(exp(q(ln d, 0.1)), 0.1)``), directions rounded to whole degrees. Inside the cone the
  velocity (and a player's number and body) come with the sight up to ``unum_far_length`` (20 m),
  with falling probability up to ``unum_too_far_length`` (40 m).
- librcsc's validity windows: the ball's relative position is valid for 5 cycles after a sight (the
  low-level set), its position for 10 (the high-level set, the view and the neck), its velocity for
  10; a player's position for ``memory_cycles`` (30), its velocity for 5; players whose number was
  never seen are not listed. A ball believed where two looks in a row should have shown it is
  forgotten (librcsc's ghost). A player that kicked the ball knows where its kick sent it.
- Self-localisation as librcsc's (``_localise``): at each look the face from the nearest line the
  line of sight crosses, the position from the sectors of the flags in the cone (their distances
  quantised with ``quantize_step_l``), blended with the prediction when it saw itself the cycle
  before; between looks its own move; its velocity from sense_body (speed to 0.01, direction
  truncated to whole degrees, turned by the face it believes); its neck turned by whole degrees,
  believed from sense_body's truncated neck. Everything it remembers is placed from where it
  believes it stands, and its vectors describe that belief.
- ``fullstate=True`` is HFO's ``--fullstate``: everything is seen exactly every cycle.

Every team sees the pitch as if it attacked the goal at x = +52.5 (the defense's coordinates are
rotated by 180 degrees), so the same situation seen by either team gives the same vector.

The compiled kernels read the layout (``sim.features``) and the pitch (``sim.geometry``) as module
constants, which numba freezes into its cache; the cache notices changes to this file only, so after
changing those constants delete ``sim/__pycache__/perception*.nb*``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim import features as F
from sim.geometry import PITCH
from sim.params import ServerParams
from sim.world import normalize_angle

_LANDMARKS = np.array([(x, y) for _, x, y in F.LANDMARKS], dtype=np.float64)
_HALF_LENGTH, _HALF_WIDTH = PITCH.half_length, PITCH.half_width
_GOAL = np.array([_HALF_LENGTH, 0.0])
NEVER_SEEN = np.iinfo(np.int64).max // 2  #: memory age of an object never seen


def quantize(values: np.ndarray, step: float) -> np.ndarray:
    return np.round(values / step) * step


def quantize_distance(distance: np.ndarray, step: float) -> np.ndarray:
    """rcssserver's distance quantisation for seen objects."""
    safe = np.maximum(distance, 1e-6)
    return quantize(np.exp(quantize(np.log(safe), step)), 0.1)


class Perception:
    """Per-player memories of the ball and the other players, updated once a cycle.

    The per-cycle work runs in numba-compiled loops (``_look`` and ``_low_level``): a 1v1 cycle
    needs two 68-value vectors, and numpy's per-call overhead on such small arrays would cost more
    than the physics."""

    def __init__(self, params: ServerParams, offense: int, defense: int, fullstate: bool = False):
        self.params = params
        self.offense, self.defense = offense, defense
        self.num_players = offense + defense
        self.fullstate = fullstate
        n, objects = self.num_players, self.num_players + 1
        # the feature vectors name players by HFO's uniform numbers (offense 7, 11, ...; defense 1, 2, ...)
        self.unums = np.concatenate(F.hfo_unums(offense, defense)).astype(np.float64)
        self.memory_position = np.zeros((n, objects, 2))
        self.memory_velocity = np.zeros((n, objects, 2))
        self.memory_body = np.zeros((n, objects))
        # cycles since each object's position and velocity were last seen (one array: the compiled
        # kernels' calls cost per argument)
        self.ages = np.full((2, n, objects), NEVER_SEEN, dtype=np.int64)
        self.memory_age, self.velocity_age = self.ages[0], self.ages[1]
        self.identified = np.zeros((n, objects), dtype=np.bool_)
        self.visible = np.zeros((n, objects), dtype=np.bool_)
        # the view of HFO's agents: neck angle (relative to the body), how many looks in a row should
        # have shown the ball where it was believed and did not (librcsc's ghost count), view mode
        # (0 narrow, 1 normal, 2 wide), rcssserver's counter of visual ticks since the last see, and
        # this cycle's look asked for by the seat's behaviour (``request_look``; -1: none)
        self.view = np.zeros((6, n))
        self.neck, self.ball_ghost, self.view_mode, self.see_count = self.view[:4]
        self.view[4:] = -1.0
        #: librcsc's direction counts: per 5-degree sector (team's frame), cycles since a look covered it
        self.dir_counts = np.zeros((n, DIR_DIVS), dtype=np.int64)
        self.cycles = 0  #: cycles since the reset (the visual sender's ticks follow them)
        #: whether each is the goalie, its team and its seat in the team
        self.roles = np.zeros((3, n), dtype=np.int64)
        if defense:
            self.roles[0, offense] = 1
        self.roles[1, offense:] = 1
        self.roles[2] = np.concatenate([np.arange(offense), np.arange(defense)])
        #: what each believes of itself with noise on (librcsc's SelfObject): position, velocity, body
        self.estimate = np.zeros((n, 5))
        #: its position error, cycles since its position was seen, last cycle's true position and body,
        #: the neck it believes (degrees) and its true neck (radians, as rcssserver keeps it)
        self.localisation = np.zeros((n, 8))
        self.localisation[:, _POS_COUNT] = -1.0
        self._key = 0
        self._ball_contact = np.zeros(n, dtype=np.bool_)
        # for each team: its players' seat indices, and the object indices of teammates and opponents
        offense_ids = np.arange(offense, dtype=np.int64) + 1
        defense_ids = np.arange(defense, dtype=np.int64) + 1 + offense
        self._teams = []
        for sign, ids, others in ((1.0, offense_ids, defense_ids), (-1.0, defense_ids, offense_ids)):
            mates = np.array([[j for j in ids if j != i] for i in ids], dtype=np.int64).reshape(
                len(ids), max(len(ids) - 1, 0)
            )
            opponents = np.tile(others, (len(ids), 1)).reshape(len(ids), len(others))
            self._teams.append((sign, ids - 1, mates, opponents))
        self._scalars = np.array(
            [
                params.visible_distance,
                params.view_width / 2,
                params.quantize_step,
                params.ball_decay,
                params.player_decay,
                params.player_size,
                params.ball_size,
                params.kickable_margin,
                params.goal_post_radius,
                params.stamina_max,
                float(params.memory_cycles),
                params.player_rand,
            ]
        )
        self._kicked = np.zeros(n, dtype=np.bool_)
        self._requested = False

    #: views of ``ages`` and ``view``: a copy (pickle, deepcopy) rebuilds them, so they stay views
    _VIEWS = ("memory_age", "velocity_age", "neck", "ball_ghost", "view_mode", "see_count")

    def __getstate__(self) -> dict:
        return {key: value for key, value in self.__dict__.items() if key not in self._VIEWS}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.memory_age, self.velocity_age = self.ages
        self.neck, self.ball_ghost, self.view_mode, self.see_count = self.view[:4]

    def reset(self, seed: int = 0, keep: bool = False) -> None:
        """A new trial: forget everything, or with ``keep`` only learn that each player was placed
        (the beliefs, necks and views carried on, as an HFO agent process carries its world model);
        ``seed`` seeds the draws of what a look reports."""
        # the draws of what a look reports: a hash of (this key, cycle, viewer, object), so that a
        # trial's sights depend on its seed (and, carried, on the cycle count it starts at) alone
        self._key = int(np.random.SeedSequence((seed, 1)).generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))
        if keep and self.cycles:
            self.localisation[:, _POS_COUNT] = _PLACED_CARRIED
            return
        self.ages[:] = NEVER_SEEN
        self.identified[:] = False
        self.localisation[:, _POS_COUNT] = -1.0  # placed: it knows where (until its first look)
        self.localisation[:, _NECK_BELIEF] = 0.0
        self.localisation[:, _NECK_RADIANS] = 0.0
        # a trial's first look: ahead, wide (nothing known: View_Tactical's wide view), at once
        self.neck[:] = 0.0
        self.view_mode[:] = 2
        self.see_count[:] = 8
        self.ball_ghost[:] = 0.0
        self.view[4:] = -1.0
        self.dir_counts[:] = 1000  # (WorldModel's constructor: nothing seen yet)
        self.cycles = 0

    def update(self, world) -> None:
        """One cycle: memories drift on, each player turns its neck, looks when rcssserver sends it a
        see message, then chooses its view for the next look."""
        kicked = self._kicked
        if world.kicked_by or kicked.any():
            kicked[:] = False
            kicked[world.kicked_by] = True
        # the visual sender's ticks in this cycle: 8 every 3 cycles (100 ms cycles, 37.5 ms ticks)
        ticks = (8 * (self.cycles + 1)) // 3 - (8 * self.cycles) // 3
        self.cycles += 1  # (after the call: the kernel draws from this cycle's number)
        _look(
            world.position,
            world.velocity,
            world.body_angle,
            self.memory_position,
            self.memory_velocity,
            self.memory_body,
            self.ages,
            self.identified,
            self.visible,
            self.view,
            self.roles,
            self.estimate,
            self.localisation,
            self._key,
            self.cycles,
            ticks,
            kicked,
            self.dir_counts,
            self._scalars,
            self.fullstate,
        )
        if self._requested:
            self.view[4:] = -1.0
            self._requested = False

    def request_look(self, player: int, view_mode: int = -1, neck: int = -1) -> None:
        """The look ``player``'s behaviour asks for in this cycle, instead of HFO's defaults
        (``Agent::actionImpl``: View_Tactical, and the neck to the ball or scanning): ``view_mode``
        0 narrow, 1 normal, 2 wide (-1: View_Tactical's); ``neck`` ``NECK_STILL`` for no neck
        command (-1: the default). It holds for the next ``update`` only."""
        self.view[4, player], self.view[5, player] = view_mode, neck
        self._requested = True

    def percept(self, world, player: int) -> list[dict]:
        """What ``player`` sees this cycle, as rcssserver's see message would say it: for each visible
        object (``"ball"`` or ``("offense"|"defense", unum)``) the distance, direction (degrees,
        relative to the body), distance change, direction change and, for players, body direction.
        Call after ``update``; for inspection and clients, not the hot path."""
        me = world.position[player + 1]
        my_velocity = world.velocity[player + 1]
        seen = []
        for obj in range(self.num_players + 1):
            if not self.visible[player, obj]:
                continue
            offset = world.position[obj] - me
            distance = float(np.hypot(*offset))
            direction = (np.degrees(np.arctan2(offset[1], offset[0])) - world.body_angle[player] + 180) % 360 - 180
            unit = offset / max(distance, 1e-9)
            relative_velocity = world.velocity[obj] - my_velocity
            entry = {
                "object": "ball"
                if obj == 0
                else (("offense", obj) if obj <= self.offense else ("defense", obj - self.offense)),
                "distance": float(quantize_distance(np.array(distance), self.params.quantize_step))
                if not self.fullstate
                else distance,
                "direction": float(np.round(direction)) if not self.fullstate else float(direction),
                "distance_change": float(relative_velocity @ unit),
                "direction_change": float(
                    np.degrees((unit[0] * relative_velocity[1] - unit[1] * relative_velocity[0]) / max(distance, 1e-9))
                ),
            }
            if obj > 0:
                relative_body = world.body_angle[obj - 1] - world.body_angle[player]
                entry["body_direction"] = float((relative_body + 180) % 360 - 180)
            seen.append(entry)
        return seen

    # -- low-level features ---------------------------------------------------------------------
    def low_level(self, world) -> list[np.ndarray]:
        """The HFO low-level vector of every player, in seat order."""
        out: list[np.ndarray] = [None] * self.num_players  # type: ignore[list-item]
        contact = self._ball_contact
        contact[:] = False
        contact[world.collided_with_ball] = True
        for sign, players, mates, opponents in self._teams:
            if len(players) == 0:
                continue
            block = np.empty((len(players), F.low_level_size(mates.shape[1], opponents.shape[1])))
            _low_level(
                block,
                players,
                mates,
                opponents,
                sign,
                world.position,
                world.velocity,
                world.body_angle,
                world.stamina,
                world.frozen,
                world.last_action_ok,
                contact,
                self.memory_position,
                self.memory_velocity,
                self.memory_body,
                self.ages,
                self.identified,
                self.unums,
                _LANDMARKS,
                world.posts,
                self._scalars,
                self.estimate,
                self.fullstate,
            )
            for row, player in enumerate(players):
                out[player] = block[row]
        return out

    # -- high-level features --------------------------------------------------------------------
    def high_level(self, world) -> list[np.ndarray]:
        """HFO's high-level set, 10 + 6T + 3O + 2 values per player (invalid = -2)."""
        p = self.params
        out: list[np.ndarray] = [None] * self.num_players  # type: ignore[list-item]
        kickable = world.kickable()
        for sign, players, mates, opponents in self._teams:
            flip = 0.0 if sign > 0 else 180.0
            for row, player in enumerate(players):
                # with noise on, what the player believes of itself
                position, body = (
                    (world.position[player + 1], world.body_angle[player])
                    if self.fullstate
                    else (self.estimate[player, 0:2], self.estimate[player, 4])
                )
                me = sign * position
                values = [
                    F.normalize(me[0], 0.0, _HALF_LENGTH),
                    F.normalize(me[1], -_HALF_WIDTH, _HALF_WIDTH),
                    ((body + flip + 180.0) % 360.0 - 180.0) / 180.0,
                ]
                if self.memory_age[player, 0] < BALL_POS_VALID:
                    ball = sign * self.memory_position[player, 0]
                    values += [F.normalize(ball[0], 0.0, _HALF_LENGTH), F.normalize(ball[1], -_HALF_WIDTH, _HALF_WIDTH)]
                else:
                    values += [-2.0, -2.0]
                values.append(1.0 if kickable[player] else -1.0)
                goal = _GOAL - me
                values.append(F.proximity(np.hypot(*goal)) * 1.0)
                values.append(np.degrees(np.arctan2(goal[1], goal[0])) / 180.0)
                known_opponents = [
                    sign * self.memory_position[player, j]
                    for j in opponents[row]
                    if self.memory_age[player, j] < p.memory_cycles and self.identified[player, j]
                ]
                values.append(open_goal_angle(me, known_opponents, p) / 180.0)
                if known_opponents:
                    values.append(F.proximity(min(np.hypot(*(o - me)) for o in known_opponents)))
                else:
                    values.append(-2.0)
                mate_rows = []
                for j in mates[row]:
                    if self.memory_age[player, j] >= p.memory_cycles or not self.identified[player, j]:
                        mate_rows.append(([-2.0] * 6, np.inf))
                        continue
                    mate = sign * self.memory_position[player, j]
                    goal_angle = open_goal_angle(mate, known_opponents, p) / 180.0
                    nearest = min((np.hypot(*(o - mate)) for o in known_opponents), default=None)
                    pass_angle = open_pass_angle(me, mate, known_opponents) / 180.0
                    mate_rows.append(
                        (
                            [
                                goal_angle,
                                -2.0 if nearest is None else float(F.proximity(nearest)),
                                pass_angle,
                                float(F.normalize(mate[0], 0.0, _HALF_LENGTH)),
                                float(F.normalize(mate[1], -_HALF_WIDTH, _HALF_WIDTH)),
                                self.unums[j - 1] / 100.0,
                            ],
                            np.hypot(*(mate - me)),
                        )
                    )
                mate_rows.sort(key=lambda item: item[1])
                for fields, _ in mate_rows:
                    values += fields[:3]
                for fields, _ in mate_rows:
                    values += fields[3:]
                opponent_rows = []
                for j in opponents[row]:
                    if self.memory_age[player, j] >= p.memory_cycles or not self.identified[player, j]:
                        opponent_rows.append(([-2.0, -2.0, -2.0], np.inf))
                        continue
                    other = sign * self.memory_position[player, j]
                    opponent_rows.append(
                        (
                            [
                                float(F.normalize(other[0], 0.0, _HALF_LENGTH)),
                                float(F.normalize(other[1], -_HALF_WIDTH, _HALF_WIDTH)),
                                self.unums[j - 1] / 100.0,
                            ],
                            np.hypot(*(other - me)),
                        )
                    )
                opponent_rows.sort(key=lambda item: item[1])
                for fields, _ in opponent_rows:
                    values += fields
                values.append(1.0 if world.last_action_ok[player] else -1.0)
                values.append(float(F.normalize(world.stamina[player], 0.0, p.stamina_max)))
                out[player] = np.asarray(values, dtype=np.float64)
        return out


def open_goal_angle(origin: np.ndarray, opponents: list[np.ndarray], params: ServerParams) -> float:
    """The widest angle (degrees) between the goal posts, seen from ``origin``, that no opponent
    blocks (each opponent shadows its body width plus a margin)."""
    half = PITCH.goal_half_width
    top = np.degrees(np.arctan2(-half - origin[1], _HALF_LENGTH - origin[0]))
    bottom = np.degrees(np.arctan2(half - origin[1], _HALF_LENGTH - origin[0]))
    low, high = min(top, bottom), max(top, bottom)
    blocked = []
    for other in opponents:
        offset = other - origin
        distance = float(np.hypot(*offset))
        if distance < 1e-6 or offset[0] <= 0:
            continue
        centre = np.degrees(np.arctan2(offset[1], offset[0]))
        width = np.degrees(np.arcsin(min(1.0, (params.player_size + 0.5) / distance)))
        blocked.append((centre - width, centre + width))
    return _largest_gap(low, high, blocked)


def open_pass_angle(origin: np.ndarray, target: np.ndarray, opponents: list[np.ndarray]) -> float:
    """The smallest angle between the pass line to ``target`` and any opponent nearer than it."""
    offset = target - origin
    pass_distance = float(np.hypot(*offset))
    direction = np.degrees(np.arctan2(offset[1], offset[0]))
    best = 180.0
    for other in opponents:
        o = other - origin
        if np.hypot(*o) > pass_distance:
            continue
        angle = abs((np.degrees(np.arctan2(o[1], o[0])) - direction + 180.0) % 360.0 - 180.0)
        best = min(best, angle)
    return best


def _largest_gap(low: float, high: float, blocked: list[tuple[float, float]]) -> float:
    edges = sorted((max(a, low), min(b, high)) for a, b in blocked if b > low and a < high)
    best, cursor = 0.0, low
    for a, b in edges:
        best = max(best, a - cursor)
        cursor = max(cursor, b)
    return max(best, high - cursor)


# -- compiled kernels --------------------------------------------------------------------------------
# _scalars: visible_distance, half view width, quantize_step, ball_decay, player_decay, player_size,
# ball_size, kickable_margin, goal_post_radius, stamina_max, memory_cycles, player_rand


# librcsc's validity windows (``PlayerConfig``: the counts below which an estimate is used)
BALL_RPOS_VALID = 5  #: cycles the ball's position relative to self stays valid (the low-level set)
BALL_POS_VALID = 10  #: ... its global position (the high-level set, the agent's view and neck)
BALL_VEL_VALID = 10  #: ... its velocity
PLAYER_VEL_VALID = 5  #: ... a player's velocity (its position: ``ServerParams.memory_cycles``, 30)
MAX_NECK = 90.0  #: rcssserver's max_neck_angle
NECK_STILL = 1.0  #: ``Perception.request_look``'s neck: no turn_neck command this cycle
#: rcssserver's unum_far_length and unum_too_far_length: beyond the first a player's number and an
#: object's velocity come with falling probability, beyond the second never
UNUM_FAR, UNUM_TOO_FAR = 20.0, 40.0


# librcsc's direction counts (WorldModel::M_dir_count): for each of 72 sectors of 5 degrees, the
# cycles since a look covered it, at most 10; Neck_ScanField looks where their sum is largest
DIR_DIVS = 72
DIR_STEP = 360.0 / DIR_DIVS


@njit(cache=True)
def _deg(angle):
    """librcsc's AngleDeg::normalize_angle: onto [-180, 180]."""
    if angle < -360.0 or angle > 360.0:
        angle = np.fmod(angle, 360.0)
    if angle < -180.0:
        angle += 360.0
    if angle > 180.0:
        angle -= 360.0
    return angle


@njit(cache=True)
def _is_left_of(angle, other):
    """librcsc's AngleDeg::isLeftOf: ``angle`` lies counter-clockwise-before ``other`` (both on [-180, 180])."""
    diff = other - angle
    return (0.0 < diff < 180.0) or diff < -180.0


@njit(cache=True)
def _dir_count(counts, angle):
    """librcsc's WorldModel::dirCount (``angle`` on [-180, 180], in the team's frame)."""
    index = int((angle - 0.5 + 180.0) / DIR_STEP)
    if index < 0 or index > DIR_DIVS - 1:
        index = 0
    return counts[index]


@njit(cache=True)
def _update_dir_count(counts, face, width, moving):
    """librcsc's WorldModel::updateDirCount (world_model.cpp 4604): a look of ``width`` degrees
    around ``face`` sets the counts of the sectors it covers to 0, a sector's margin of 2.5 degrees
    (3.5 when the player moved more than 0.5 m in its last step) inside each edge."""
    margin = DIR_STEP * 0.5 + 1.0 if moving else DIR_STEP * 0.5
    left_limit = _deg(face - width * 0.5 + margin)
    right_limit = _deg(face + width * 0.5 - margin)
    index = int((_deg(face - width * 0.5) - 0.5 + 180.0) / DIR_STEP)
    direction = _deg(-180.0 + DIR_STEP * index)
    while _is_left_of(direction, left_limit):
        direction = _deg(direction + DIR_STEP)
    while _is_left_of(direction, right_limit):
        index = min(max(int((direction - 0.5 + 180.0) / DIR_STEP), 0), DIR_DIVS - 1)
        counts[index] = 0
        direction = _deg(direction + DIR_STEP)


@njit(cache=True)
def _dir_range_sum(counts, angle, width):
    """The sum of librcsc's WorldModel::dirRangeCount over ``width`` degrees around ``angle``."""
    direction = _deg(angle - width * 0.5) if width > DIR_STEP else angle
    total, added = 0, 0.0
    while added < width:
        total += _dir_count(counts, direction)
        added += DIR_STEP
        direction = _deg(direction + DIR_STEP)
    return total


@njit(cache=True)
def _in_rect(x, y, left, right, top, bottom):
    """librcsc's Rect2D::contains (edges included)."""
    return left <= x <= right and top <= y <= bottom


@njit(cache=True)
def _looks_on_pitch(x, y, angle, width):
    """Neck_ScanField::calcAngleDefault's pitch check: a face 20 m out inside the pitch, its cone's
    edges inside the pitch widened by 3 m, or either in the rectangle by the opponent's goal."""
    for offset, margin in ((0.0, 0.0), (-0.5, 3.0), (0.5, 3.0)):
        rad = math.radians(angle + offset * width)
        px, py = x + 20.0 * math.cos(rad), y + 20.0 * math.sin(rad)
        inside = _in_rect(
            px, py, -_HALF_LENGTH - margin, _HALF_LENGTH + margin, -_HALF_WIDTH - margin, _HALF_WIDTH + margin
        )
        if not inside and not _in_rect(px, py, _HALF_LENGTH - 3.0, _HALF_LENGTH + 7.0, -15.0, 15.0):
            return False
    return True


@njit(cache=True)
def _scan_default(counts, x, y, body, width, consider_pitch):
    """Neck_ScanField::calcAngleDefault (neck_scan_field.cpp 167): over the faces the neck can
    reach, the view width's window of direction counts (its width less 1.5 sectors) with the largest
    sum, its face on the pitch if ``consider_pitch``; the body's direction if none beats 0. librcsc's
    window skips a sector at each step (it reads the next one after advancing): so does this."""
    left_start = _deg(body + (-MAX_NECK - width * 0.5))
    scan_range = 2.0 * MAX_NECK + width
    shrunk = width - DIR_STEP * 1.5
    best = _deg(left_start + scan_range * 0.5)
    if scan_range < shrunk:
        return best
    size = int(np.rint(shrunk / DIR_STEP))
    window = np.empty(size + int(scan_range / DIR_STEP) + 2, dtype=np.int64)
    angle, total = left_start, 0
    for k in range(size):
        window[k] = _dir_count(counts, angle)
        total += window[k]
        angle = _deg(angle + DIR_STEP)
    first, last = 0, size
    best_sum = 0
    added = shrunk
    while True:
        face = _deg(angle - shrunk * 0.5)
        if total > best_sum and (not consider_pitch or _looks_on_pitch(x, y, face, width)):
            best, best_sum = face, total
        total -= window[first]  # the window's sum, kept as it slides
        first += 1
        added += DIR_STEP
        angle = _deg(angle + DIR_STEP)
        window[last] = _dir_count(counts, angle)
        total += window[last]
        last += 1
        if added > scan_range:
            break
    return best


@njit(cache=True)
def _scan_field(counts, x, y, body, face, width):
    """Neck_ScanField::execute (neck_scan_field.cpp 61), as a direction to face in the team's frame.
    In a wide view near either end of the pitch (|x| > 37.5 m) it faces the point (26.25, 0)
    (calcAngleForWidePitchEdge; its side-line test compares |y| with 42.5 m, off the pitch);
    Neck_ScanPlayers needs 22 players known, more than HFO has, so never applies; else the least
    recently seen directions (calcAngleDefault), without the pitch check when that keeps the face
    within 5 degrees of the current one."""
    if width >= 180.0:
        target_x, target = _HALF_LENGTH * 0.5, False
        if abs(y) > _HALF_LENGTH - 10.0:
            edge_x = min(_HALF_LENGTH - 7.0, (_HALF_LENGTH - 7.0) * 0.7 * x * 0.3)
            angle, target = math.degrees(math.atan2(-y, edge_x - x)), True
        if abs(x) > _HALF_LENGTH - 15.0:
            angle, target = math.degrees(math.atan2(-y, target_x - x)), True
        if target:
            return angle
    angle = _scan_default(counts, x, y, body, width, True)
    if abs(_deg(angle - face)) < 5.0:
        angle = _scan_default(counts, x, y, body, width, False)
    return angle


@njit(cache=True)
def _nearest_to_ball(memory_position, memory_age, i, n):
    """How far from the ball the known player nearest to it is (librcsc's getTeammateNearestToBall and
    getOpponentNearestToBall with a count of at most 10), from what player ``i`` knew last cycle."""
    nearest = np.inf
    for j in range(1, n + 1):
        if j == i + 1 or memory_age[i, j] - 1 > 10:
            continue
        gap = math.sqrt(
            (memory_position[i, j, 0] - memory_position[i, 0, 0]) ** 2
            + (memory_position[i, j, 1] - memory_position[i, 0, 1]) ** 2
        )
        nearest = min(nearest, gap)
    return nearest


@njit(cache=True)
def _neck_target(x, y, body, face, width, ball_count, bx, by, nearest, kickable_area, visible_distance, counts):
    """The neck HFO's agent asks for (relative to the body, degrees; Agent::actionImpl, HFO
    agent.cpp 262): Neck_TurnToBallOrScan while the ball's position is valid (its count below 10),
    Neck_ScanField otherwise. ``x, y, body`` are where it will stand and face after this cycle's
    move, ``face`` its face now, ``width`` the view it asked for, all in its team's frame.

    Neck_TurnToBallOrScan (neck_turn_to_ball_or_scan.cpp 53): ball seen in the last look, or no neck
    turn brings it into view (beyond max_neck + width / 2 + 2): Neck_ScanField. Else Neck_TurnToBall
    (basic_actions.cpp 279): the ball not at the cone's centre but 10 degrees inside one of its
    edges (20 when the ball is 2.1-15 m away and a player within 0.3 m of kicking it), the edge on
    the side whose directions were seen longer ago (dirRangeCount); Neck_ScanPlayers' variant
    needs 11 opponents known."""
    if ball_count < BALL_POS_VALID and ball_count > 0:
        to_ball = _deg(math.degrees(math.atan2(by - y, bx - x)) - body)
        if abs(to_ball) <= MAX_NECK + width * 0.5:  # (the +2 of the first test is within this one)
            margin = max(0.0, width * 0.5 - 10.0)
            distance = math.sqrt((bx - x) ** 2 + (by - y) ** 2)
            if 0.7 * visible_distance < distance < 15.0 and nearest < kickable_area + 0.3:
                margin = max(0.0, width * 0.5 - 20.0)
            left = min(max(to_ball - margin, -MAX_NECK), MAX_NECK)
            right = min(max(to_ball + margin, -MAX_NECK), MAX_NECK)
            left_sum = _dir_range_sum(counts, _deg(body + left), width)
            right_sum = _dir_range_sum(counts, _deg(body + right), width)
            return left if left_sum > right_sum else right
    return _deg(_scan_field(counts, x, y, body, face, width) - body)


@njit(cache=True)
def _look(
    position,
    velocity,
    body_angle,
    memory_position,
    memory_velocity,
    memory_body,
    ages,
    identified,
    visible,
    view,
    roles,
    estimate,
    localisation,
    key,
    cycle,
    ticks,
    kicked,
    dir_counts,
    scalars,
    fullstate,
):
    """One cycle of every player's sight, as HFO's agents have it (see ``Perception``)."""
    memory_age, velocity_age = ages[0], ages[1]
    neck, ball_ghost, view_mode, see_count = view[0], view[1], view[2], view[3]
    goalie, team, slot = roles[0], roles[1], roles[2]
    n = body_angle.shape[0]
    visible_distance, normal_half, step = scalars[0], scalars[1], scalars[2]
    kickable_area = scalars[5] + scalars[6] + scalars[7]
    player_memory, player_rand = scalars[10], scalars[11]
    # the localisation's scratch (none needed with fullstate)
    size = 0 if fullstate else 1
    points, seen, found = np.empty((512 * size, 2)), np.empty((_MARKERS.shape[0] * size, 3)), np.empty(5 * size)
    for i in range(n):
        ox, oy = position[i + 1, 0], position[i + 1, 1]
        if fullstate:
            for j in range(n + 1):
                if j == i + 1:
                    visible[i, j] = False
                    continue
                memory_position[i, j, 0], memory_position[i, j, 1] = position[j, 0], position[j, 1]
                memory_velocity[i, j, 0], memory_velocity[i, j, 1] = velocity[j, 0], velocity[j, 1]
                memory_body[i, j] = body_angle[j - 1] if j > 0 else 0.0
                memory_age[i, j], velocity_age[i, j] = 0, 0
                identified[i, j] = True
                visible[i, j] = True
            continue
        # where it believes it is: placed, it knows; then librcsc's SelfObject::update moves it on
        # by its own move (Touchline: the move the server made, noise included) and adds
        # player_rand x the move to the position's error
        loc = localisation[i]
        turned = 0.0  # how far its body turned in the last step (the neck decision's current face)
        placed = loc[_POS_COUNT] < 0.0
        first_look = loc[_POS_COUNT] == -1.0  # a fresh trial's: the neck ahead (a carried one keeps its rule)
        if placed:
            estimate[i, 0], estimate[i, 1] = ox, oy
            estimate[i, 2], estimate[i, 3] = velocity[i + 1, 0], velocity[i + 1, 1]
            estimate[i, 4] = body_angle[i]
            loc[_ERR_X], loc[_ERR_Y], loc[_POS_COUNT] = 0.0, 0.0, 1000.0
        else:
            dx, dy = ox - loc[_PREV_X], oy - loc[_PREV_Y]
            estimate[i, 0] += dx
            estimate[i, 1] += dy
            turned = normalize_angle(body_angle[i] - loc[_PREV_BODY])
            estimate[i, 4] = normalize_angle(estimate[i, 4] + turned)
            moved = player_rand * math.sqrt(dx * dx + dy * dy)
            loc[_ERR_X] += moved
            loc[_ERR_Y] += moved
            loc[_POS_COUNT] = min(loc[_POS_COUNT] + 1.0, 1000.0)
        loc[_PREV_X], loc[_PREV_Y], loc[_PREV_BODY] = ox, oy, body_angle[i]
        true_x, true_y = ox, oy
        ox, oy, body = estimate[i, 0], estimate[i, 1], estimate[i, 4]
        # what it knew moves on one cycle (librcsc's BallObject/PlayerObject::update)
        for j in range(n + 1):
            visible[i, j] = False
            if j == i + 1 or memory_age[i, j] >= NEVER_SEEN:
                continue
            decay = scalars[3] if j == 0 else scalars[4]
            memory_position[i, j, 0] += memory_velocity[i, j, 0]
            memory_position[i, j, 1] += memory_velocity[i, j, 1]
            memory_velocity[i, j, 0] *= decay
            memory_velocity[i, j, 1] *= decay
            memory_age[i, j] += 1
            velocity_age[i, j] = min(velocity_age[i, j] + 1, NEVER_SEEN)
        if kicked[i] and memory_age[i, 0] < NEVER_SEEN:
            # a player that kicked the ball knows where its kick sent it (librcsc's BallObject::update
            # with the kick it queued; the server's kick noise aside)
            memory_position[i, 0, 0] = ox + position[0, 0] - true_x
            memory_position[i, 0, 1] = oy + position[0, 1] - true_y
            memory_velocity[i, 0, 0], memory_velocity[i, 0, 1] = velocity[0, 0], velocity[0, 1]
            velocity_age[i, 0] = 0
        if view[4, i] >= 0.0:  # the view this cycle's behaviour asked for (request_look)
            view_mode[i] = view[4, i]
        half = normal_half * (0.5 if view_mode[i] == 0 else (1.0 if view_mode[i] == 1 else 2.0))
        # the neck, as HFO's agent turns it each cycle (Agent::actionImpl, from what it knew after
        # the last cycle's look: the ball's count there is one less than its age here), in its
        # team's frame (librcsc's world model; the pitch checks below are not symmetric)
        sign, flip = (1.0, 0.0) if team[i] == 0 else (-1.0, 180.0)
        counts = dir_counts[i]
        wanted = 0.0  # a trial's first look: ahead (no cycle before it to decide in)
        if view[5, i] == NECK_STILL:  # no neck command this cycle: the neck stays
            wanted = loc[_NECK_BELIEF]
        elif not first_look:
            wanted = _neck_target(
                sign * ox,
                sign * oy,
                _deg(body + flip),
                _deg(body - turned + flip + loc[_NECK_BELIEF]),
                2.0 * half,
                memory_age[i, 0] - 1,
                sign * memory_position[i, 0, 0],
                sign * memory_position[i, 0, 1],
                _nearest_to_ball(memory_position, memory_age, i, n),
                kickable_area,
                visible_distance,
                counts,
            )
        # the direction counts age by one each cycle, at most 10 (WorldModel::update)
        for k in range(DIR_DIVS):
            counts[k] = min(counts[k] + 1, 10)
        # the turn: librcsc (ActionEffector::setTurnNeck) sends a whole-degree moment that keeps the
        # neck it believes within +-max_neck; rcssserver (Player::turn_neck) turns the neck, in
        # radians, within its range; librcsc moves its belief by the moment (SelfObject::update) and
        # takes sense_body's neck, truncated to whole degrees (BodySenderPlayerV5), when the two
        # differ by more than half a degree (SelfObject::updateAfterSenseBody): so it may believe
        # its neck one degree off, which its body then takes from its face
        believed = loc[_NECK_BELIEF]
        moment = np.rint(_deg(wanted - believed))  # (an AngleDeg: the shorter way round)
        turned_to = _deg(believed + moment)
        if turned_to > MAX_NECK:
            moment = np.rint(MAX_NECK - believed)
        elif turned_to < -MAX_NECK:
            moment = np.rint(-MAX_NECK - believed)
        limit = MAX_NECK * (math.pi / 180.0)
        loc[_NECK_RADIANS] = min(max(loc[_NECK_RADIANS] + moment * (math.pi / 180.0), -limit), limit)
        believed = min(max(believed + moment, -MAX_NECK), MAX_NECK)
        sensed = float(int(loc[_NECK_RADIANS] * (180.0 / math.pi)))
        loc[_NECK_BELIEF] = sensed if abs(believed - sensed) > 0.5 else believed
        neck[i] = loc[_NECK_RADIANS] * (180.0 / math.pi)
        # the look: rcssserver's visual sender ticks every quarter send_step (37.5 ms: 2 or 3 ticks a
        # cycle, SyncTimer::run) and sends a see message every 2, 4 or 8 ticks for a narrow (45),
        # normal (90) or wide (180 degree) view (Player::change_view, VisualSenderPlayerV1::
        # sendVisual; HFO's agents do not ask for synch_see); inside the cone objects come with
        # distance and direction, and velocity and number up to unum_far_length, with falling
        # probability up to unum_too_far_length (sendHighBall, sendHighPlayer); within
        # visible_distance outside the cone, with distance and direction only
        interval = 2 if view_mode[i] == 0 else (4 if view_mode[i] == 1 else 8)
        looks = False
        for _ in range(ticks):
            see_count[i] += 1
            if see_count[i] >= interval:
                see_count[i] = 0
                looks = True
        true_face = body_angle[i] + neck[i]
        _sense_velocity(estimate, velocity, i, true_face, estimate[i, 4] + loc[_NECK_BELIEF])
        if looks:
            # where it is and faces, from the landmarks of this look (librcsc's localizeSelf, in its
            # team's frame), its position blended with the last one's prediction if it saw itself
            # the cycle before (SelfObject::updatePosBySee)
            found_what = _localise(
                sign * true_x,
                sign * true_y,
                normalize_angle(true_face + flip),
                half,
                visible_distance,
                _MARKERS,
                _LANDMARK_TABLE,
                points,
                seen,
                key,
                cycle,
                slot[i],
                found,
            )
            if found_what >= 1:
                estimate[i, 4] = normalize_angle(found[0] - flip - loc[_NECK_BELIEF])
            if found_what == 2:
                x, y, error_x, error_y = sign * found[1], sign * found[2], found[3], found[4]
                if loc[_POS_COUNT] == 1.0:
                    if loc[_ERR_X] < error_x:
                        x += (estimate[i, 0] - x) * (error_x / (loc[_ERR_X] + error_x))
                        error_x = (loc[_ERR_X] + error_x) * 0.5
                    if loc[_ERR_Y] < error_y:
                        y += (estimate[i, 1] - y) * (error_y / (loc[_ERR_Y] + error_y))
                        error_y = (loc[_ERR_Y] + error_y) * 0.5
                estimate[i, 0], estimate[i, 1] = x, y
                loc[_ERR_X], loc[_ERR_Y], loc[_POS_COUNT] = error_x, error_y, 0.0
            ox, oy, body = estimate[i, 0], estimate[i, 1], estimate[i, 4]
            face = body + loc[_NECK_BELIEF]
            _sense_velocity(estimate, velocity, i, true_face, face)  # librcsc's updateVelDirAfterSee
            for j in range(n + 1):
                if j == i + 1:
                    continue
                dx, dy = position[j, 0] - true_x, position[j, 1] - true_y
                distance = math.sqrt(dx * dx + dy * dy)
                relative = normalize_angle(math.degrees(math.atan2(dy, dx)) - true_face)
                in_cone = abs(relative) < half
                if not in_cone and distance > visible_distance:
                    continue
                visible[i, j] = True
                # rcssserver: d' = q(exp(q(ln d, step)), 0.1); directions in whole degrees; librcsc
                # (localizeBallRelative, localizePlayer) places the object at the middle of the
                # distances that show d' (ObjectTable's movable table), from where it believes it
                # stands and faces
                shown = int(np.rint(math.exp(np.rint(math.log(distance + 1e-10) / step) * step) / 0.1))
                quantized = shown * 0.1
                middle = _MOVABLE_TABLE[0, shown]
                heading = math.radians(np.round(relative) + face)
                cos_h, sin_h = math.cos(heading), math.sin(heading)
                memory_position[i, j, 0] = ox + middle * cos_h
                memory_position[i, j, 1] = oy + middle * sin_h
                if memory_age[i, j] >= NEVER_SEEN:  # first sight: no velocity known yet
                    memory_velocity[i, j, 0], memory_velocity[i, j, 1] = 0.0, 0.0
                memory_age[i, j] = 0
                far = min(max((quantized - UNUM_FAR) / (UNUM_TOO_FAR - UNUM_FAR), 0.0), 1.0)
                if in_cone and (far == 0.0 or _uniform(key, cycle, i, j) >= far):
                    # the velocity from the distance and direction changes (rcssserver calcVel:
                    # the change of distance over the distance to 0.02, the direction's to 0.1
                    # degree); librcsc adds its own velocity to the relative one, for the ball
                    # the mean over the ends of both changes' and the direction's ranges
                    # (localizeBallRelative), for a player the changes as sent (localizePlayer)
                    change_x = velocity[j, 0] - velocity[i + 1, 0]
                    change_y = velocity[j, 1] - velocity[i + 1, 1]
                    along = (change_x * dx + change_y * dy) / distance if distance > 0.0 else 0.0
                    turn = (
                        math.degrees((change_y * dx - change_x * dy) / distance / distance) if distance > 0.0 else 0.0
                    )
                    turn = 0.0 if turn == 0.0 else np.rint(turn / 0.1) * 0.1
                    ratio = np.rint(along / distance / 0.02) * 0.02 if distance > 0.0 else 0.0
                    if j == 0:
                        radial = ratio * middle * _CORNERS_COS
                        lateral = math.radians(turn) * middle * _CORNERS_COS
                    else:
                        radial, lateral = quantized * ratio, math.radians(turn) * middle
                    memory_velocity[i, j, 0] = estimate[i, 2] + radial * cos_h - lateral * sin_h
                    memory_velocity[i, j, 1] = estimate[i, 3] + radial * sin_h + lateral * cos_h
                    velocity_age[i, j] = 0
                    if j > 0:  # its body, in whole degrees from the face (rcssserver serializePlayer)
                        memory_body[i, j] = normalize_angle(
                            np.rint(normalize_angle(body_angle[j - 1] - true_face)) + face
                        )
                        identified[i, j] = True
            if loc[_POS_COUNT] <= 10.0:
                # librcsc's WorldModel::updateAfterSee (world_model.cpp 975) with the position known:
                # the look's sectors are seen (updateDirCount) and a ball believed where the look
                # should have shown it, and not seen, is a ghost; twice in a row, forgotten
                # (checkGhost, world_model.cpp 4468; BallObject::setGhost: its count to 1000)
                speed = math.sqrt(estimate[i, 2] ** 2 + estimate[i, 3] ** 2)
                _update_dir_count(dir_counts[i], _deg(face + flip), 2.0 * half, speed / scalars[4] > 0.5)
                ball_age = memory_age[i, 0]
                if visible[i, 0]:
                    ball_ghost[i] = 0.0
                elif ball_age < BALL_POS_VALID:
                    ball_speed = math.sqrt(memory_velocity[i, 0, 0] ** 2 + memory_velocity[i, 0, 1] ** 2)
                    reach = (
                        visible_distance
                        - speed / scalars[4] * 0.1
                        - ball_speed / scalars[3] * 0.05
                        - 0.12 * min(4, ball_age)
                        - 0.25
                    )
                    dx, dy = memory_position[i, 0, 0] - ox, memory_position[i, 0, 1] - oy
                    off = abs(normalize_angle(math.degrees(math.atan2(dy, dx)) - face))
                    if dx * dx + dy * dy < reach * reach or off < half - 5.0:
                        if ball_ghost[i] > 0.0:
                            memory_age[i, 0] = 1000
                        ball_ghost[i] += 1.0
        # the view for the next look (HFO's View_Tactical::doDefault, from what the player knows)
        ball_age = memory_age[i, 0]
        if ball_age >= BALL_POS_VALID:
            view_mode[i] = 2
            continue
        bx, by = memory_position[i, 0, 0], memory_position[i, 0, 1]
        ball_distance = math.sqrt((bx - ox) ** 2 + (by - oy) ** 2)
        to_ball = abs(normalize_angle(math.degrees(math.atan2(by - oy, bx - ox)) - body))
        if goalie[i] and ball_distance > kickable_area:
            goal_x = _HALF_LENGTH  # the defense's goal
            if ball_distance > 10.0 or bx < goal_x - 16.5 or math.sqrt((bx - goal_x) ** 2 + by * by) > 20.0:
                beyond = to_ball - MAX_NECK
                if beyond > normal_half - 3.0:
                    view_mode[i] = 2
                    continue
                if beyond > normal_half * 0.5 - 3.0:
                    view_mode[i] = 1
                    continue
        if ball_distance > 40.0:
            view_mode[i] = 2
            continue
        if ball_distance > 20.0:
            view_mode[i] = 1
            continue
        if ball_distance > 10.0 and to_ball > 120.0:
            view_mode[i] = 2
            continue
        if not goalie[i] and ball_distance > 10.0:
            mate, other = 1000.0, 1000.0
            for j in range(1, n + 1):
                if j == i + 1 or memory_age[i, j] >= player_memory:
                    continue
                gap = math.sqrt((memory_position[i, j, 0] - bx) ** 2 + (memory_position[i, j, 1] - by) ** 2)
                if team[j - 1] == team[i]:
                    mate = min(mate, gap)
                else:
                    other = min(other, gap)
            if mate > 5.0 and other > 5.0:
                view_mode[i] = 1
                continue
        view_mode[i] = 0  # View_Synch: narrow, a look every cycle


@njit(cache=True)
def _sense_velocity(estimate, velocity, i, true_face, face):
    """Player ``i``'s velocity from sense_body (rcssserver BodySenderPlayerV6::sendVelocity: the
    speed to 0.01, its direction from the face truncated to whole degrees; librcsc's SelfObject::
    updateAfterSenseBody, updateVelDirAfterSee: half a degree added away from 0, turned by the
    face it believes, ``face``)."""
    vx, vy = velocity[i + 1, 0], velocity[i + 1, 1]
    speed = np.rint(math.sqrt(vx * vx + vy * vy) / 0.01) * 0.01
    sensed = float(int(normalize_angle(math.degrees(math.atan2(vy, vx)) - true_face)))
    sensed += 0.5 if sensed > 0.0 else (-0.5 if sensed < 0.0 else 0.0)
    heading = math.radians(face + sensed)
    estimate[i, 2], estimate[i, 3] = speed * math.cos(heading), speed * math.sin(heading)


@njit(cache=True)
def _uniform(key, cycle, i, j):
    """A uniform draw in [0, 1) from (key, cycle, i, j): splitmix64's finaliser over their mix."""
    z = np.uint64(key) ^ (np.uint64(cycle) << np.uint64(16)) ^ (np.uint64(i) << np.uint64(8)) ^ np.uint64(j)
    return _splitmix(z + np.uint64(0x9E3779B97F4A7C15))


@njit(cache=True)
def _splitmix(z):
    """splitmix64's finaliser of ``z``, as a uniform float in [0, 1) (its top 53 bits)."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) / 9007199254740992.0


@njit(cache=True)
def _proximity(distance, max_distance):
    return 2.0 * (1.0 - min(max(distance / max_distance, 0.0), 1.0)) - 1.0


@njit(cache=True)
def _norm(value, low, high):
    return min(max(2.0 * (value - low) / (high - low) - 1.0, -1.0), 1.0)


@njit(cache=True)
def _relative(out, index, x, y, cos_b, sin_b, max_distance):
    """Write (sin, cos, proximity) of the team-frame vector (x, y) seen from a body at angle b."""
    along = x * cos_b + y * sin_b
    across = -x * sin_b + y * cos_b
    length = math.sqrt(along * along + across * across)
    if length > 1e-9:
        out[index], out[index + 1] = across / length, along / length
    else:
        out[index], out[index + 1] = 0.0, 1.0
    out[index + 2] = _proximity(length, max_distance)
    return length


@njit(cache=True)
def _opponent_controls_ball(sx, sy, opponents, memory_position, memory_age, frozen, kickable_area, i):
    """librcsc's rule for a ball an opponent may kick (``WorldModel::updatePlayerStateCache``,
    ``check_player_kickable``, then ``updateJustBeforeDecision``): the known opponent nearest the
    ball, unless it is tackling or seen less recently than the ball (then the next one), has the
    ball within its kickable area widened by the errors of both distances (2% of each distance from
    self, at most 0.25 m each); a player who cannot kick the ball itself then takes the ball's
    velocity as zero."""
    bx, by = memory_position[i, 0, 0], memory_position[i, 0, 1]
    ball_error = min(0.25, math.sqrt((bx - sx) ** 2 + (by - sy) ** 2) * 0.02)
    ball_age = memory_age[i, 0]
    best, nearest = np.inf, -1
    for k in range(opponents.shape[0]):
        j = opponents[k]
        if memory_age[i, j] >= NEVER_SEEN:
            continue
        gap = math.sqrt((memory_position[i, j, 0] - bx) ** 2 + (memory_position[i, j, 1] - by) ** 2)
        if frozen[j - 1] > 0 or memory_age[i, j] > ball_age + 1:
            continue
        if gap < best:
            best, nearest = gap, j
    if nearest < 0:
        return False
    ox, oy = memory_position[i, nearest, 0], memory_position[i, nearest, 1]
    opponent_error = min(0.25, math.sqrt((ox - sx) ** 2 + (oy - sy) ** 2) * 0.02)
    return best < kickable_area + ball_error + opponent_error


@njit(cache=True)
def _low_level(
    block,
    players,
    mates,
    opponents,
    sign,
    position,
    velocity,
    body_angle,
    stamina,
    frozen,
    last_action_ok,
    ball_contact,
    memory_position,
    memory_velocity,
    memory_body,
    ages,
    identified,
    unums,
    landmarks,
    posts,
    scalars,
    estimate,
    fullstate,
):
    memory_age, velocity_age = ages[0], ages[1]
    player_size, ball_size, kickable_margin, post_radius = scalars[5], scalars[6], scalars[7], scalars[8]
    stamina_max, memory_cycles = scalars[9], scalars[10]
    max_distance = F.MAX_DISTANCE
    flip = 0.0 if sign > 0 else 180.0
    teammates, others = mates.shape[1], opponents.shape[1]
    n = body_angle.shape[0]
    tolerance = 0.02
    scratch = np.zeros(3)
    for row in range(players.shape[0]):
        out = block[row]
        out[:] = 0.0
        i = players[row]
        # itself: exact with fullstate, else what it believes (its localisation)
        if fullstate:
            sx, sy, svx, svy, sbody = (
                position[i + 1, 0],
                position[i + 1, 1],
                velocity[i + 1, 0],
                velocity[i + 1, 1],
                body_angle[i],
            )
        else:
            sx, sy, svx, svy, sbody = estimate[i, 0], estimate[i, 1], estimate[i, 2], estimate[i, 3], estimate[i, 4]
        px, py = sign * sx, sign * sy
        vx, vy = sign * svx, sign * svy
        body = math.radians(sbody + flip)
        cos_b, sin_b = math.cos(body), math.sin(body)
        out[F.SELF_POSITION_VALID], out[F.SELF_VELOCITY_VALID] = 1.0, 1.0
        speed = _relative(scratch, 0, vx, vy, cos_b, sin_b, max_distance)
        # HFO (lowlevel_feature_extractor.cpp, ExtractFeatures): the angle of the body seen from the
        # velocity, sin(body - velocity direction): the opposite sign of the other relative angles
        out[F.SELF_VELOCITY_ANGLE_SIN], out[F.SELF_VELOCITY_ANGLE_COS] = -scratch[0], scratch[1]
        out[F.SELF_SPEED] = _norm(speed, F.SELF_SPEED_RANGE[0], F.SELF_SPEED_RANGE[1])
        out[F.SELF_BODY_SIN], out[F.SELF_BODY_COS] = sin_b, cos_b
        out[F.STAMINA] = _norm(stamina[i], 0.0, stamina_max)
        out[F.FROZEN] = 1.0 if frozen[i] > 0 else -1.0
        # contacts, from the true state (a player feels what it touches); with the ball, the server's
        # own collision of the last cycle (rcssserver reports it in sense_body, librcsc's
        # collidesWithBall), not a distance: a player just pushed apart from the ball touches it
        bx, by = position[0, 0] - position[i + 1, 0], position[0, 1] - position[i + 1, 1]
        ball_gap = math.sqrt(bx * bx + by * by) - player_size - ball_size
        out[F.COLLIDING_BALL] = 1.0 if ball_contact[i] else -1.0
        touching = -1.0
        for j in range(n):
            if j != i:
                dx, dy = position[j + 1, 0] - position[i + 1, 0], position[j + 1, 1] - position[i + 1, 1]
                if math.sqrt(dx * dx + dy * dy) <= 2 * player_size + tolerance:
                    touching = 1.0
        out[F.COLLIDING_PLAYER] = touching
        touching = -1.0
        for k in range(posts.shape[0]):
            dx, dy = posts[k, 0] - position[i + 1, 0], posts[k, 1] - position[i + 1, 1]
            if math.sqrt(dx * dx + dy * dy) <= player_size + post_radius + tolerance:
                touching = 1.0
        out[F.COLLIDING_POST] = touching
        # librcsc (SelfObject::updateBallInfo): kickable within the kickable area less a 0.055 m buffer
        # (the buffer of a ball seen this cycle, as under fullstate)
        out[F.KICKABLE] = 1.0 if ball_gap <= kickable_margin - F.KICKABLE_BUFFER else -1.0
        for k in range(landmarks.shape[0]):
            landmark = F.LANDMARK_START + 3 * k
            _relative(out, landmark, landmarks[k, 0] - px, landmarks[k, 1] - py, cos_b, sin_b, max_distance)
        edges = F.OUT_OF_BOUNDS_START
        out[edges] = _proximity(max(px, 0.0), F.OUT_OF_BOUNDS_X)
        out[edges + 1] = _proximity(max(_HALF_LENGTH - px, 0.0), F.OUT_OF_BOUNDS_X)
        out[edges + 2] = _proximity(max(_HALF_WIDTH + py, 0.0), F.OUT_OF_BOUNDS_Y)
        out[edges + 3] = _proximity(max(_HALF_WIDTH - py, 0.0), F.OUT_OF_BOUNDS_Y)
        # the ball, from memory: its position while librcsc's relative position is valid, its
        # velocity while its velocity is (HFO: rposValid, velValid; 0, 0, 0 when not)
        if memory_age[i, 0] < BALL_RPOS_VALID:
            out[F.BALL_POSITION_VALID] = 1.0
            _relative(
                out,
                F.BALL_ANGLE_SIN,
                sign * memory_position[i, 0, 0] - px,
                sign * memory_position[i, 0, 1] - py,
                cos_b,
                sin_b,
                max_distance,
            )
        else:
            out[F.BALL_POSITION_VALID] = -1.0
        if velocity_age[i, 0] < BALL_VEL_VALID:
            out[F.BALL_VELOCITY_VALID] = 1.0
            bvx, bvy = sign * memory_velocity[i, 0, 0], sign * memory_velocity[i, 0, 1]
            if out[F.KICKABLE] < 0.0 and _opponent_controls_ball(
                sx,
                sy,
                opponents[row],
                memory_position,
                memory_age,
                frozen,
                player_size + ball_size + kickable_margin,
                i,
            ):
                bvx, bvy = 0.0, 0.0
            ball_speed = math.sqrt(bvx * bvx + bvy * bvy)
            out[F.BALL_SPEED] = _norm(ball_speed, F.BALL_SPEED_RANGE[0], F.BALL_SPEED_RANGE[1])
            if ball_speed > 1e-9:
                out[F.BALL_VELOCITY_SIN], out[F.BALL_VELOCITY_COS] = bvy / ball_speed, bvx / ball_speed
            else:
                out[F.BALL_VELOCITY_SIN], out[F.BALL_VELOCITY_COS] = 0.0, 1.0
        else:
            out[F.BALL_VELOCITY_VALID] = -1.0
        # other players, closest first; unknown ones last, as zeros with unum -1
        start = F.FIXED_SIZE
        unum_start = F.FIXED_SIZE + F.PLAYER_FEATURES * (teammates + others)
        for group_index in range(2):
            group = mates[row] if group_index == 0 else opponents[row]
            count = group.shape[0]
            distances = np.empty(count)
            for k in range(count):
                j = group[k]
                # HFO lists only the players of x > 0 in the agent's own frame (ExtractFeatures)
                # (and only players whose number it knows: unum() > 0)
                if memory_age[i, j] < memory_cycles and identified[i, j] and sign * memory_position[i, j, 0] > 0.0:
                    dx = sign * memory_position[i, j, 0] - px
                    dy = sign * memory_position[i, j, 1] - py
                    distances[k] = math.sqrt(dx * dx + dy * dy)
                else:
                    distances[k] = np.inf
            order = np.argsort(distances, kind="mergesort")
            for slot in range(count):
                k = order[slot]
                j = group[k]
                base = start + F.PLAYER_FEATURES * slot
                if distances[k] == np.inf:
                    out[unum_start + slot] = -1.0
                    continue
                _relative(
                    out,
                    base,
                    sign * memory_position[i, j, 0] - px,
                    sign * memory_position[i, j, 1] - py,
                    cos_b,
                    sin_b,
                    max_distance,
                )
                other_body = math.radians(memory_body[i, j] + flip)
                out[base + F.PLAYER_BODY_SIN] = math.sin(other_body)
                out[base + F.PLAYER_BODY_COS] = math.cos(other_body)
                if velocity_age[i, j] >= PLAYER_VEL_VALID:  # HFO: 0, 0, 0 without a valid velocity
                    out[unum_start + slot] = unums[j - 1] / 100.0
                    continue
                ovx, ovy = sign * memory_velocity[i, j, 0], sign * memory_velocity[i, j, 1]
                other_speed = math.sqrt(ovx * ovx + ovy * ovy)
                out[base + F.PLAYER_SPEED] = _norm(other_speed, F.PLAYER_SPEED_RANGE[0], F.PLAYER_SPEED_RANGE[1])
                if other_speed > 1e-9:
                    out[base + F.PLAYER_VELOCITY_SIN] = ovy / other_speed
                    out[base + F.PLAYER_VELOCITY_COS] = ovx / other_speed
                else:
                    out[base + F.PLAYER_VELOCITY_SIN], out[base + F.PLAYER_VELOCITY_COS] = 0.0, 1.0
                out[unum_start + slot] = unums[j - 1] / 100.0
            start += F.PLAYER_FEATURES * count
            unum_start += count
        out[block.shape[1] - 1] = 1.0 if last_action_ok[i] else -1.0


# -- self-localisation (noisy setting) ---------------------------------------------------------------
def _marker_positions() -> np.ndarray:
    """rcssserver's landmarks, as librcsc's ``ObjectTable::createLandmarkMap`` places them: the two
    goals (first), the centre flags, the corners, the penalty boxes' corners and centres, the goal
    posts' flags and the flags 5 m outside the pitch every 10 m."""
    hl, hw, gw = PITCH.half_length, PITCH.half_width, PITCH.goal_half_width
    px, pw = PITCH.penalty_box_x, PITCH.penalty_box_half_width
    out = [(-hl, 0.0), (hl, 0.0), (0.0, 0.0), (0.0, -hw), (0.0, hw)]
    out += [(sx * hl, sy * hw) for sx in (-1, 1) for sy in (-1, 1)]
    out += [(sx * px, y) for sx in (-1, 1) for y in (-pw, 0.0, pw)]
    out += [(sx * hl, sy * gw) for sx in (-1, 1) for sy in (-1, 1)]
    out += [(x, sy * (hw + 5.0)) for x in range(-50, 51, 10) for sy in (-1, 1)]
    out += [(sx * (hl + 5.0), y) for y in range(-30, 31, 10) for sx in (-1, 1)]
    return np.array(out, dtype=np.float64)


def _distance_table(step: float) -> np.ndarray:
    """For each distance rcssserver can show an object at (in tenths of a metre: ``q(exp(q(ln d,
    step)), 0.1)``), the middle and the half-width of the true distances that show it: librcsc's
    ``ObjectTable`` tables (``createTable``; static for landmarks, movable for the ball and the
    players), computed from the server's quantisation."""
    bins = np.arange(math.floor(math.log(1e-3) / step), math.ceil(math.log(200.0) / step) + 1)
    shown = np.rint(np.exp(bins * step) / 0.1).astype(np.int64)
    low = np.full(shown.max() + 1, np.inf)
    high = np.zeros(shown.max() + 1)
    np.minimum.at(low, shown, np.exp((bins - 0.5) * step))
    np.maximum.at(high, shown, np.exp((bins + 0.5) * step))
    low[0] = 0.0
    table = np.stack([(low + high) / 2, (high - low) / 2])
    table[:, ~np.isfinite(low)] = 0.0
    return table


_MARKERS = _marker_positions()
_GOALS = 2  #: the first markers are the goals (a goal seen from behind shows as one)
_LANDMARK_TABLE = _distance_table(ServerParams().quantize_step_l)
_MOVABLE_TABLE = _distance_table(ServerParams().quantize_step)
#: librcsc's ball velocity is the mean over its range's corners, each direction 1 degree (the sight's
#: 0.5 and the face's) either side: cos(1 degree) of the middle one
_CORNERS_COS = math.cos(math.radians(1.0))
POINTS_KEPT = 50  #: librcsc's ``resamplePoints``: candidate points topped up to 50
FILTER_MARKERS = 30  #: ... and at most 30 markers after the nearest filter them
# the per-player estimate of itself (``Perception.localisation`` columns): position error (x, y),
# cycles since the position was seen, the true position and body of the last cycle (for the dead
# reckoning between sights), the neck it believes and the server's neck in radians
_ERR_X, _ERR_Y, _POS_COUNT, _PREV_X, _PREV_Y, _PREV_BODY, _NECK_BELIEF, _NECK_RADIANS = range(8)
_PLACED_CARRIED = -2.0  #: ``_POS_COUNT`` of a player placed for a carried trial (-1: a fresh trial's)


@njit(cache=True)
def _draw(key, cycle, slot, count):
    """A uniform draw in [0, 1) from (key, cycle, seat in its team, count), for the localisation's
    resampling (splitmix64's finaliser, as ``_uniform``; by seat in the team, so that mirrored
    situations draw alike)."""
    z = np.uint64(key) ^ (np.uint64(cycle) << np.uint64(32)) ^ (np.uint64(slot) << np.uint64(24)) ^ np.uint64(count)
    return _splitmix(z + np.uint64(0xD1B54A32D192ED03))


@njit(cache=True)
def _shown_landmark(distance):
    """rcssserver's landmark distance in tenths of a metre (quantize_step_l 0.01)."""
    return int(np.rint(math.exp(np.rint(math.log(distance + 1e-10) / 0.01) * 0.01) / 0.1))


@njit(cache=True)
def _filter(points, count, mx, my, distance, error, direction, direction_error):
    """librcsc's ``updatePointsBy``: keep the points inside the sector around marker (mx, my) from
    which it shows at ``distance`` +- ``error`` and whose direction from the marker is ``direction``
    +- ``direction_error`` (degrees)."""
    low, high = max(distance - error, 0.0), distance + error
    cx, cy = math.cos(math.radians(direction)), math.sin(math.radians(direction))
    cos_error = math.cos(math.radians(direction_error))
    kept = 0
    for k in range(count):
        rx, ry = points[k, 0] - mx, points[k, 1] - my
        r = math.sqrt(rx * rx + ry * ry)
        if low <= r <= high and rx * cx + ry * cy >= r * cos_error:
            points[kept, 0], points[kept, 1] = points[k, 0], points[k, 1]
            kept += 1
    return kept


@njit(cache=True)
def _generate(points, mx, my, distance, error, direction, direction_error):
    """librcsc's ``generatePoints``: a grid over the sector of the nearest marker, up to 16
    distances by 32 directions."""
    dist_range = 2.0 * error
    dist_loop = min(max(int(math.ceil(dist_range / max(0.01, error / 16.0))), 2), 16)
    dist_inc = dist_range / (dist_loop - 1)
    dir_range = 2.0 * direction_error
    circum = 2.0 * distance * math.pi * (dir_range / 360.0)
    dir_loop = min(max(int(math.ceil(circum / max(0.01, circum / 32.0))), 2), 32)
    dir_inc = dir_range / (dir_loop - 1)
    count = 0
    for a in range(dir_loop):
        angle = math.radians(direction - direction_error + a * dir_inc)
        ux, uy = math.cos(angle), math.sin(angle)
        for d in range(dist_loop):
            r = distance - error + d * dist_inc
            points[count, 0], points[count, 1] = mx + ux * r, my + uy * r
            count += 1
    return count


@njit(cache=True)
def _generate_nearest(points, seen, markers, table, estimate, direction_error):
    """librcsc's ``generatePoints`` in the sector of the nearest seen marker (``seen`` row 0)."""
    nearest, shown = int(seen[0, 2]), int(seen[0, 0])
    return _generate(
        points,
        markers[nearest, 0],
        markers[nearest, 1],
        table[0, shown],
        table[1, shown],
        seen[0, 1] + estimate + 180.0,
        direction_error,
    )


@njit(cache=True)
def _filter_by_markers(
    points, n, first, stop, seen, markers, table, estimate, direction_error, key, cycle, slot, draws
):
    """librcsc's ``updatePointsBy`` over the seen markers ``first``..``stop - 1`` (nearest first): the
    candidates each marker's sector keeps, resampled after each (``resamplePoints``); when none is
    left, the nearest marker's sector again (``generatePoints``). Returns the count and the draws."""
    for m in range(first, stop):
        k, shown = int(seen[m, 2]), int(seen[m, 0])
        n = _filter(
            points,
            n,
            markers[k, 0],
            markers[k, 1],
            table[0, shown],
            table[1, shown],
            seen[m, 1] + estimate + 180.0,
            direction_error,
        )
        if n == 0:
            n = _generate_nearest(points, seen, markers, table, estimate, direction_error)
        else:
            n, draws = _resample(points, n, key, cycle, slot, draws)
    return n, draws


@njit(cache=True)
def _resample(points, count, key, cycle, slot, draws):
    """librcsc's ``resamplePoints`` with at least one point left: top the points up to 50 with
    copies of random ones, each moved by up to 0.01 m on each axis."""
    if count == 0 or count >= POINTS_KEPT:
        return count, draws
    for k in range(count, POINTS_KEPT):
        source = 0 if count == 1 else min(int(_draw(key, cycle, slot, draws) * count), count - 1)
        draws += 1
        points[k, 0] = points[source, 0] + 0.02 * _draw(key, cycle, slot, draws) - 0.01
        points[k, 1] = points[source, 1] + 0.02 * _draw(key, cycle, slot, draws + 1) - 0.01
        draws += 2
    return POINTS_KEPT, draws


@njit(cache=True)
def _localise(px, py, face, half, visible_distance, markers, table, points, seen, key, cycle, slot, out):
    """What librcsc's ``LocalizationDefault`` makes of one see message, in the player's team frame:
    ``out`` = (face, x, y, error x, error y). Returns 0 if it cannot tell its face, 1 if only its
    face, 2 if its face and position.

    The message (rcssserver ``VisualSenderPlayerV1``): ``sendLines``, inside the pitch the first of
    the left, right, top and bottom lines the line of sight crosses (up to two outside), with its
    direction in whole degrees and its distance along the line of sight; ``sendHighFlag``, every
    landmark inside the cone with its distance (quantize_step_l) and direction, and within
    visible_distance outside it the same without its name. librcsc: the face from the nearest line
    (``getFaceDirByLines``; from the nearest and the farthest markers without a line,
    ``getFaceDirByMarkers``), error 0.5 degrees; the position from the markers sorted by distance
    (``localizeSelf``): a grid over the nearest one's sector, filtered by the others' sectors and
    topped up after each (``updatePointsByMarkers``), then by the nearest unnamed one matched to the
    landmark within 3 m (``updatePointsByBehindMarker``), averaged (``averagePoints``)."""
    hl, hw = _HALF_LENGTH, _HALF_WIDTH
    face_rad = math.radians(face)
    inside = abs(px) < hl and abs(py) < hw
    lines, best_line, best_distance, best_dir = 0, -1, np.inf, 0.0
    for line in range(4):
        if lines >= (1 if inside else 2):
            break
        if line < 2:  # left, right: vertical
            at = -hl if line == 0 else hl
            normal = (0.0 if px < at else math.pi) if line == 0 else (math.pi if px > at else 0.0)
            to_line = at - px
        else:  # top, bottom
            at = -hw if line == 2 else hw
            normal = (
                (0.5 * math.pi if py < at else -0.5 * math.pi)
                if line == 2
                else (-0.5 * math.pi if py > at else 0.5 * math.pi)
            )
            to_line = at - py
        sight = math.radians(normalize_angle(math.degrees(normal - face_rad)))
        if abs(sight) >= 0.5 * math.pi:
            continue
        cross = to_line * math.tan(sight)
        cross = py - cross if line < 2 else px + cross
        if cross < (-hw if line < 2 else -hl) or cross > (hw if line < 2 else hl):
            continue
        lines += 1
        shown = _shown_landmark(abs(to_line / math.cos(sight)))
        if shown < best_distance:
            best_distance, best_line = shown, line
            best_dir = np.rint(math.degrees(sight - 0.5 * math.pi if sight > 0 else sight + 0.5 * math.pi))
    # the markers: inside the cone sorted by shown distance (stable), and the nearest unnamed one
    count, behind, behind_distance, behind_dir, behind_goal = 0, -1, np.inf, 0.0, False
    ahead_x, ahead_y, cos_half = math.cos(face_rad), math.sin(face_rad), math.cos(math.radians(half))
    for k in range(markers.shape[0]):
        dx, dy = markers[k, 0] - px, markers[k, 1] - py
        distance = math.sqrt(dx * dx + dy * dy)
        # (the cone, |direction| < half, tested first without the angle: most markers are outside)
        if dx * ahead_x + dy * ahead_y <= distance * cos_half - 1e-9 and distance > visible_distance:
            continue
        relative = normalize_angle(math.degrees(math.atan2(dy, dx)) - face)
        shown = _shown_landmark(distance)
        if abs(relative) < half:
            position = count
            while position > 0 and seen[position - 1, 0] > shown:
                seen[position] = seen[position - 1]
                position -= 1
            seen[position, 0], seen[position, 1], seen[position, 2] = shown, np.rint(relative), k
            count += 1
        elif distance <= visible_distance and shown < behind_distance:
            behind, behind_distance = k, shown
            behind_dir, behind_goal = np.rint(relative), k < _GOALS
    if best_line >= 0:
        angle = best_dir + 90.0 if best_dir < 0.0 else best_dir - 90.0
        base = (180.0, 0.0, -90.0, 90.0)[best_line]
        estimate = base - angle + (180.0 if lines >= 2 else 0.0)
    elif count >= 2:
        first, last = int(seen[0, 2]), int(seen[count - 1, 2])
        d1, d2 = table[0, int(seen[0, 0])], table[0, int(seen[count - 1, 0])]
        a1, a2 = math.radians(seen[0, 1]), math.radians(seen[count - 1, 1])
        gap_seen = math.atan2(d1 * math.sin(a1) - d2 * math.sin(a2), d1 * math.cos(a1) - d2 * math.cos(a2))
        gap = math.atan2(markers[first, 1] - markers[last, 1], markers[first, 0] - markers[last, 0])
        estimate = math.degrees(gap - gap_seen)
    else:
        return 0
    estimate = normalize_angle(estimate)
    out[0] = estimate
    if count == 0:
        return 1
    direction_error = 1.0  # the direction's 0.5 degrees and the face's (getDirRange)
    n = _generate_nearest(points, seen, markers, table, estimate, direction_error)
    n, draws = _filter_by_markers(
        points,
        n,
        1,
        min(count, FILTER_MARKERS + 1),
        seen,
        markers,
        table,
        estimate,
        direction_error,
        key,
        cycle,
        slot,
        0,
    )
    _average(points, n, out)
    if behind >= 0:
        # the unnamed marker is taken as the landmark nearest the estimate within 3 m (a goal: the
        # goal on the estimate's side)
        if behind_goal:
            match = 0 if out[1] < 0.0 else 1
        else:
            match, closest = -1, 9.0
            for k in range(markers.shape[0]):
                gap = (markers[k, 0] - out[1]) ** 2 + (markers[k, 1] - out[2]) ** 2
                if gap < closest:
                    match, closest = k, gap
        if match >= 0:
            shown = int(behind_distance)
            mx, my, distance, error = markers[match, 0], markers[match, 1], table[0, shown], table[1, shown]
            kept = _filter(points, n, mx, my, distance, error, behind_dir + estimate + 180.0, direction_error)
            if kept == 0:
                n = _generate(points, mx, my, distance, error, behind_dir + estimate + 180.0, direction_error)
                n, draws = _filter_by_markers(
                    points,
                    n,
                    0,
                    min(count, 20),
                    seen,
                    markers,
                    table,
                    estimate,
                    direction_error,
                    key,
                    cycle,
                    slot,
                    draws,
                )
            else:
                n = kept
            _average(points, n, out)
    return 2


@njit(cache=True)
def _average(points, count, out):
    """librcsc's ``averagePoints``: the mean of the points, and half their range on each axis."""
    sx, sy = 0.0, 0.0
    low_x, high_x, low_y, high_y = np.inf, -np.inf, np.inf, -np.inf
    for k in range(count):
        x, y = points[k, 0], points[k, 1]
        sx += x
        sy += y
        low_x, high_x, low_y, high_y = min(low_x, x), max(high_x, x), min(low_y, y), max(high_y, y)
    out[1], out[2] = sx / count, sy / count
    out[3], out[4] = (high_x - low_x) / 2, (high_y - low_y) / 2
