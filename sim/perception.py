"""What each player perceives, and the HFO feature vectors computed from it.

Sensing model (rcssserver's, simplified where it makes no difference to a feature vector):

- A player sees the ball and other players inside its view cone (``view_width`` degrees around its
  body direction) and anything within ``visible_distance`` all round.
- Distances are quantised as rcssserver does: ``d' = q(exp(q(ln d, 0.1)), 0.1)``; directions are
  rounded to whole degrees. Velocities of seen objects are taken as seen (rcssserver's distance and
  direction changes determine them for near objects).
- What it does not see it remembers, as agent2d's world model does: the last seen position moves on
  with the last seen velocity, decaying, and the memory is *valid* for ``memory_cycles`` cycles.
- Self-localisation is taken as exact: agent2d localises from dozens of flags to within
  centimetres, so the player's own position, velocity, body angle and stamina are not perturbed.
- ``fullstate=True`` removes the cone, the quantisation and the memory: everything is seen exactly.

Every team sees the pitch as if it attacked the goal at x = +52.5 (the defense's coordinates are
rotated by 180 degrees), so the same situation seen by either team gives the same vector.
"""

from __future__ import annotations

import numpy as np

from sim import features as F
from sim.params import ServerParams

_LANDMARKS = np.array([(x, y) for _, x, y in F.LANDMARKS], dtype=np.float64)


def quantize(values: np.ndarray, step: float) -> np.ndarray:
    return np.round(values / step) * step


def quantize_distance(distance: np.ndarray, step: float) -> np.ndarray:
    """rcssserver's distance quantisation for seen objects."""
    safe = np.maximum(distance, 1e-6)
    return quantize(np.exp(quantize(np.log(safe), step)), 0.1)


class Perception:
    """Per-player memories of the ball and the other players, updated once a cycle."""

    def __init__(self, params: ServerParams, offense: int, defense: int, fullstate: bool = False):
        self.params = params
        self.offense, self.defense = offense, defense
        self.num_players = offense + defense
        self.fullstate = fullstate
        n, objects = self.num_players, self.num_players + 1
        self.sign = np.concatenate([np.ones(offense), -np.ones(defense)])
        self.unums = np.concatenate([np.arange(1, offense + 1), np.arange(1, defense + 1)]).astype(np.float64)
        self.memory_position = np.zeros((n, objects, 2))
        self.memory_velocity = np.zeros((n, objects, 2))
        self.memory_body = np.zeros((n, objects))
        self.memory_age = np.full((n, objects), np.iinfo(np.int64).max // 2, dtype=np.int64)
        self.visible = np.zeros((n, objects), dtype=bool)
        decay = np.full(objects, params.player_decay)
        decay[0] = params.ball_decay
        self._decay = decay[None, :, None]
        self._self_mask = np.zeros((n, objects), dtype=bool)
        self._self_mask[np.arange(n), np.arange(n) + 1] = True
        # index tables: for each team, the object indices of teammates and of opponents
        offense_ids = np.arange(offense) + 1
        defense_ids = np.arange(defense) + 1 + offense
        self._teams = []
        for ids, others in ((offense_ids, defense_ids), (defense_ids, offense_ids)):
            mates = np.array([[j for j in ids if j != i] for i in ids], dtype=np.int64).reshape(len(ids), -1)
            opponents = np.tile(others, (len(ids), 1)).reshape(len(ids), -1)
            self._teams.append((ids - 1, mates, opponents))

    def reset(self) -> None:
        self.memory_age[:] = np.iinfo(np.int64).max // 2

    # -- the percept ------------------------------------------------------------------------------
    def update(self, world) -> None:
        """Look once: refresh memories of what each player sees, age the rest."""
        p = self.params
        position, velocity = world.position, world.velocity
        bodies = np.concatenate([[0.0], world.body_angle])
        observers = position[1:]
        delta = position[None, :, :] - observers[:, None, :]  # (n, objects, 2)
        if self.fullstate:
            self.memory_position[:] = position[None]
            self.memory_velocity[:] = velocity[None]
            self.memory_body[:] = bodies[None]
            self.memory_age[:] = 0
            self.visible[:] = ~self._self_mask
            return
        distance = np.hypot(delta[..., 0], delta[..., 1])
        world_direction = np.degrees(np.arctan2(delta[..., 1], delta[..., 0]))
        relative = (world_direction - world.body_angle[:, None] + 180.0) % 360.0 - 180.0
        visible = (distance <= p.visible_distance) | (np.abs(relative) <= p.view_width / 2)
        visible &= ~self._self_mask
        seen_distance = quantize_distance(distance, p.quantize_step)
        seen_direction = np.radians(np.round(relative) + world.body_angle[:, None])
        seen = observers[:, None, :] + seen_distance[..., None] * np.stack(
            [np.cos(seen_direction), np.sin(seen_direction)], axis=-1
        )
        # unseen objects drift on in memory
        self.memory_position += self.memory_velocity
        self.memory_velocity *= self._decay
        self.memory_age += 1
        self.memory_position[visible] = seen[visible]
        self.memory_velocity[visible] = np.broadcast_to(velocity[None], delta.shape)[visible]
        self.memory_body[visible] = np.broadcast_to(bodies[None], distance.shape)[visible]
        self.memory_age[visible] = 0
        self.visible = visible

    # -- low-level features ---------------------------------------------------------------------
    def low_level(self, world) -> list[np.ndarray]:
        """The HFO low-level vector of every player, in seat order."""
        out: list[np.ndarray] = [None] * self.num_players  # type: ignore[list-item]
        collisions = world.collisions()
        kickable = world.kickable()
        for team, (players, mates, opponents) in enumerate(self._teams):
            if len(players) == 0:
                continue
            sign = 1.0 if team == 0 else -1.0
            block = self._team_low_level(world, players, mates, opponents, sign, collisions, kickable)
            for row, player in enumerate(players):
                out[player] = block[row]
        return out

    def _team_low_level(self, world, players, mates, opponents, sign, collisions, kickable) -> np.ndarray:
        p = self.params
        k = len(players)
        teammates, others = mates.shape[1], opponents.shape[1]
        size = F.low_level_size(teammates, others)
        result = np.zeros((k, size))
        flip = 0.0 if sign > 0 else 180.0
        position = sign * world.position[players + 1]
        velocity = sign * world.velocity[players + 1]
        body = np.radians(world.body_angle[players] + flip)
        cos_b, sin_b = np.cos(body), np.sin(body)

        def relative(vectors: np.ndarray):
            """(sin, cos, length) of vectors given in the team frame, relative to each body."""
            x = vectors[..., 0] * cos_b.reshape((k,) + (1,) * (vectors.ndim - 2)) + vectors[..., 1] * \
                sin_b.reshape((k,) + (1,) * (vectors.ndim - 2))
            y = -vectors[..., 0] * sin_b.reshape((k,) + (1,) * (vectors.ndim - 2)) + vectors[..., 1] * \
                cos_b.reshape((k,) + (1,) * (vectors.ndim - 2))
            length = np.hypot(x, y)
            safe = np.where(length > 1e-9, length, 1.0)
            return np.where(length > 1e-9, y / safe, 0.0), np.where(length > 1e-9, x / safe, 1.0), length

        result[:, F.SELF_POSITION_VALID] = 1.0
        result[:, F.SELF_VELOCITY_VALID] = 1.0
        s, c, speed = relative(velocity)
        result[:, F.SELF_VELOCITY_ANGLE_SIN], result[:, F.SELF_VELOCITY_ANGLE_COS] = s, c
        result[:, F.SELF_SPEED] = F.normalize(speed, *F.SELF_SPEED_RANGE)
        result[:, F.SELF_BODY_SIN], result[:, F.SELF_BODY_COS] = sin_b, cos_b
        result[:, F.STAMINA] = F.normalize(world.stamina[players], 0.0, p.stamina_max)
        result[:, F.FROZEN] = np.where(world.frozen[players] > 0, 1.0, -1.0)
        with_ball, with_player, with_post = collisions
        result[:, F.COLLIDING_BALL] = np.where(with_ball[players], 1.0, -1.0)
        result[:, F.COLLIDING_PLAYER] = np.where(with_player[players], 1.0, -1.0)
        result[:, F.COLLIDING_POST] = np.where(with_post[players], 1.0, -1.0)
        result[:, F.KICKABLE] = np.where(kickable[players], 1.0, -1.0)
        s, c, distance = relative(_LANDMARKS[None, :, :] - position[:, None, :])
        landmark_block = np.stack([s, c, F.proximity(distance)], axis=-1).reshape(k, -1)
        result[:, F.LANDMARK_START:F.OUT_OF_BOUNDS_START] = landmark_block
        x, y = position[:, 0], position[:, 1]
        result[:, 46] = F.proximity(np.maximum(x, 0.0), F.OUT_OF_BOUNDS_X)
        result[:, 47] = F.proximity(np.maximum(52.5 - x, 0.0), F.OUT_OF_BOUNDS_X)
        result[:, 48] = F.proximity(np.maximum(34.0 + y, 0.0), F.OUT_OF_BOUNDS_Y)
        result[:, 49] = F.proximity(np.maximum(34.0 - y, 0.0), F.OUT_OF_BOUNDS_Y)

        # the ball, from memory
        valid = self.memory_age[players, 0] < p.memory_cycles
        ball = sign * self.memory_position[players, 0] - position
        s, c, distance = relative(ball)
        ball_velocity = sign * self.memory_velocity[players, 0]
        ball_speed = np.hypot(ball_velocity[:, 0], ball_velocity[:, 1])
        safe = np.where(ball_speed > 1e-9, ball_speed, 1.0)
        ball_block = np.stack([
            np.ones(k), s, c, F.proximity(distance), np.ones(k),
            F.normalize(ball_speed, *F.BALL_SPEED_RANGE),
            np.where(ball_speed > 1e-9, ball_velocity[:, 1] / safe, 0.0),
            np.where(ball_speed > 1e-9, ball_velocity[:, 0] / safe, 1.0),
        ], axis=1)
        ball_block[~valid] = 0.0
        ball_block[~valid, 0] = -1.0
        ball_block[~valid, 4] = -1.0
        result[:, F.BALL_POSITION_VALID:F.FIXED_SIZE] = ball_block

        # other players, closest first; unknown ones last, as zeros with unum -1
        start = F.FIXED_SIZE
        unum_start = F.FIXED_SIZE + F.PLAYER_FEATURES * (teammates + others)
        for group, count in ((mates, teammates), (opponents, others)):
            if count == 0:
                continue
            rows = players[:, None]
            known = self.memory_age[rows, group] < p.memory_cycles
            where = sign * self.memory_position[rows, group] - position[:, None, :]
            s, c, distance = relative(where)
            order = np.argsort(np.where(known, distance, np.inf), axis=1, kind="stable")
            body_other = np.radians(self.memory_body[rows, group] + flip)
            vel = sign * self.memory_velocity[rows, group]
            speed_other = np.hypot(vel[..., 0], vel[..., 1])
            safe = np.where(speed_other > 1e-9, speed_other, 1.0)
            block = np.stack([
                s, c, F.proximity(distance), np.sin(body_other), np.cos(body_other),
                F.normalize(speed_other, *F.PLAYER_SPEED_RANGE),
                np.where(speed_other > 1e-9, vel[..., 1] / safe, 0.0),
                np.where(speed_other > 1e-9, vel[..., 0] / safe, 1.0),
            ], axis=-1)
            block[~known] = 0.0
            unums = np.where(known, self.unums[group - 1] / 100.0, -1.0)
            block = np.take_along_axis(block, order[..., None], axis=1)
            unums = np.take_along_axis(unums, order, axis=1)
            result[:, start:start + F.PLAYER_FEATURES * count] = block.reshape(k, -1)
            result[:, unum_start:unum_start + count] = unums
            start += F.PLAYER_FEATURES * count
            unum_start += count
        result[:, -1] = np.where(world.last_action_ok[players], 1.0, -1.0)
        return result

    # -- high-level features --------------------------------------------------------------------
    def high_level(self, world) -> list[np.ndarray]:
        """HFO's high-level set, 10 + 6T + 3O + 2 values per player (invalid = -2)."""
        p = self.params
        out: list[np.ndarray] = [None] * self.num_players  # type: ignore[list-item]
        kickable = world.kickable()
        for team, (players, mates, opponents) in enumerate(self._teams):
            sign = 1.0 if team == 0 else -1.0
            flip = 0.0 if sign > 0 else 180.0
            for row, player in enumerate(players):
                me = sign * world.position[player + 1]
                values = [F.normalize(me[0], 0.0, 52.5), F.normalize(me[1], -34.0, 34.0),
                          ((world.body_angle[player] + flip + 180.0) % 360.0 - 180.0) / 180.0]
                if self.memory_age[player, 0] < p.memory_cycles:
                    ball = sign * self.memory_position[player, 0]
                    values += [F.normalize(ball[0], 0.0, 52.5), F.normalize(ball[1], -34.0, 34.0)]
                else:
                    values += [-2.0, -2.0]
                values.append(1.0 if kickable[player] else -1.0)
                goal = np.array([52.5, 0.0]) - me
                values.append(F.proximity(np.hypot(*goal)) * 1.0)
                values.append(np.degrees(np.arctan2(goal[1], goal[0])) / 180.0)
                known_opponents = [sign * self.memory_position[player, j] for j in opponents[row]
                                   if self.memory_age[player, j] < p.memory_cycles]
                values.append(open_goal_angle(me, known_opponents, p) / 180.0)
                if known_opponents:
                    values.append(F.proximity(min(np.hypot(*(o - me)) for o in known_opponents)))
                else:
                    values.append(-2.0)
                mate_rows = []
                for j in mates[row]:
                    if self.memory_age[player, j] >= p.memory_cycles:
                        mate_rows.append(([-2.0] * 6, np.inf))
                        continue
                    mate = sign * self.memory_position[player, j]
                    goal_angle = open_goal_angle(mate, known_opponents, p) / 180.0
                    nearest = min((np.hypot(*(o - mate)) for o in known_opponents), default=None)
                    pass_angle = open_pass_angle(me, mate, known_opponents) / 180.0
                    mate_rows.append(([goal_angle, -2.0 if nearest is None else float(F.proximity(nearest)),
                                       pass_angle, float(F.normalize(mate[0], 0.0, 52.5)),
                                       float(F.normalize(mate[1], -34.0, 34.0)), self.unums[j - 1] / 100.0],
                                      np.hypot(*(mate - me))))
                mate_rows.sort(key=lambda item: item[1])
                for fields, _ in mate_rows:
                    values += fields[:3]
                for fields, _ in mate_rows:
                    values += fields[3:]
                opponent_rows = []
                for j in opponents[row]:
                    if self.memory_age[player, j] >= p.memory_cycles:
                        opponent_rows.append(([-2.0, -2.0, -2.0], np.inf))
                        continue
                    other = sign * self.memory_position[player, j]
                    opponent_rows.append(([float(F.normalize(other[0], 0.0, 52.5)),
                                           float(F.normalize(other[1], -34.0, 34.0)),
                                           self.unums[j - 1] / 100.0], np.hypot(*(other - me))))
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
    half = params.goal_width / 2
    top = np.degrees(np.arctan2(-half - origin[1], 52.5 - origin[0]))
    bottom = np.degrees(np.arctan2(half - origin[1], 52.5 - origin[0]))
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
