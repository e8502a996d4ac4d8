"""The physical world: a pymunk space on rcssserver's geometry and rcssserver's actuators.

One ``step`` is one 100 ms cycle with rcssserver's per-cycle semantics: each command turns into an
acceleration (clipped to ``*_accel_max``), ``u = v + a`` is clipped to ``*_speed_max``, noise is added,
the bodies move by ``u`` inside pymunk (which resolves contacts with other players, the ball and the
goal posts), and the velocity decays once: ``v = decay * u``. Time inside pymunk is measured in
cycles, so a velocity is in metres per cycle, as in rcssserver. Substeps are chosen per cycle from the
fastest body so that nothing moves more than ``max_substep_distance`` per substep: a ball at
3 m/cycle takes 10 substeps, a cycle where everything is slow takes one.

Object 0 is the ball; objects 1..n are the players in seat order.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch
from numba import njit

from sim.actions import ActionType
from sim.params import ServerParams

BALL_COLLISION, PLAYER_COLLISION, POST_COLLISION = 1, 2, 3


@njit(cache=True)
def normalize_angle(degrees: float) -> float:
    """Map an angle to (-180, 180] (compiled: the actuators call it too)."""
    degrees = np.fmod(degrees, 360.0)
    if degrees > 180.0:
        degrees -= 360.0
    elif degrees <= -180.0:
        degrees += 360.0
    return degrees


@njit(cache=True)
def dash_direction_rate(direction: float, side_dash_rate: float, back_dash_rate: float) -> float:
    """rcssserver's dash efficiency by direction: 1 straight ahead, side_dash_rate at +-90 degrees,
    back_dash_rate straight behind, linear in between."""
    magnitude = abs(direction)
    if magnitude > 90.0:
        return back_dash_rate - (back_dash_rate - side_dash_rate) * (1.0 - (magnitude - 90.0) / 90.0)
    return side_dash_rate + (1.0 - side_dash_rate) * (1.0 - magnitude / 90.0)


@njit(cache=True)
def kick_effective_rate(dir_diff: float, gap: float, kick_power_rate: float, kickable_margin: float) -> float:
    """Fraction of ``power`` that reaches the ball (rcssserver's kick equation): ``dir_diff`` is the
    angle between body and ball, ``gap`` the distance between the surfaces."""
    return kick_power_rate * (1.0 - 0.25 * abs(dir_diff) / 180.0 - 0.25 * gap / kickable_margin)


class World:
    """Ball, players and goal posts; ``step`` applies one command per player and advances a cycle."""

    def __init__(self, params: ServerParams, num_players: int, goalies: tuple[bool, ...] | None = None):
        self.params = params
        self.num_players = num_players
        self.goalies = np.array(goalies if goalies is not None else [False] * num_players, dtype=bool)
        half_length, half_goal = params.pitch_length / 2, params.goal_width / 2
        self.posts = np.array(
            [[sx * half_length, sy * half_goal] for sx in (-1, 1) for sy in (-1, 1)], dtype=np.float64
        )
        count = num_players + 1
        self.position = np.zeros((count, 2))
        self.velocity = np.zeros((count, 2))
        self.body_angle = np.zeros(num_players)
        self.stamina = np.full(num_players, params.stamina_max)
        self.effort = np.ones(num_players)
        self.recovery = np.ones(num_players)
        self.frozen = np.zeros(num_players, dtype=np.int64)  # cycles left frozen after a tackle
        self.last_action_ok = np.ones(num_players, dtype=bool)
        self.caught_by = -1  # player index holding the ball after a catch, or -1
        self.kicked_by: list[int] = []  # players that touched the ball in the last cycle
        self.substeps = 1
        self._no_noise = np.zeros((num_players + 1, 6))
        self._kicked = np.zeros(num_players, dtype=np.int64)
        self._scalars = np.array([getattr(params, name) for name in _SCALARS], dtype=np.float64)
        self._radii = np.full(count, params.player_size)
        self._radii[0] = params.ball_size
        self._build_space()

    def _build_space(self) -> None:
        """A fresh pymunk space: nothing (cached contacts, the spatial index's order) survives from
        one trial into the next, so a trial's trajectory depends on its seed alone. Bodies start at
        ``self.position``."""
        params, num_players = self.params, self.num_players
        count = num_players + 1
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.damping = 1.0  # decay is applied once per cycle, by hand, as rcssserver does
        self.bodies: list[pymunk.Body] = []
        ball = pymunk.Body(params.ball_mass, pymunk.moment_for_circle(params.ball_mass, 0, params.ball_size))
        ball.position = (float(self.position[0, 0]), float(self.position[0, 1]))
        shape = pymunk.Circle(ball, params.ball_size)
        shape.elasticity, shape.friction, shape.collision_type = params.ball_elasticity, 0.0, BALL_COLLISION
        self.space.add(ball, shape)
        self.bodies.append(ball)
        for index in range(num_players):
            body = pymunk.Body(params.player_mass, float("inf"))  # orientation is ours, not pymunk's
            body.position = (float(self.position[index + 1, 0]), float(self.position[index + 1, 1]))
            shape = pymunk.Circle(body, params.player_size)
            shape.elasticity, shape.friction, shape.collision_type = 0.2, 0.0, PLAYER_COLLISION
            self.space.add(body, shape)
            self.bodies.append(body)
        for x, y in self.posts:
            post = pymunk.Circle(self.space.static_body, params.goal_post_radius, (x, y))
            post.elasticity, post.collision_type = 0.6, POST_COLLISION
            self.space.add(post)
        # bulk access to pymunk's bodies (pymunk.batch), in pymunk's own order of bodies
        ids = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(self.space, pymunk.batch.BodyFields.BODY_ID, ids)
        native_ids = np.frombuffer(ids.int_buf(), dtype=np.int64)
        index_of = {body.id: index for index, body in enumerate(self.bodies)}
        # pymunk lists its static body too (the posts hang on it): its records are skipped
        native = [(row, index_of[int(i)]) for row, i in enumerate(native_ids) if int(i) in index_of]
        self._native_rows = np.array([row for row, _ in native], dtype=np.int64)
        self._native_order = np.array([index for _, index in native], dtype=np.int64)
        rows, order = self._native_rows, self._native_order
        if np.array_equal(order, np.arange(count)) and np.array_equal(rows, rows[0] + np.arange(count)):
            # the usual case: pymunk keeps our order, so plain slices replace fancy indexing
            self._native_rows, self._native_order = slice(int(rows[0]), int(rows[0]) + count), slice(0, count)
        self._io = np.zeros((len(native_ids), 4))  # x, y, vx, vy per pymunk body, pymunk's order
        self._io_batch = pymunk.batch.Buffer()
        self._io_batch.set_float_buf(self._io.ravel())
        self._state_batch = pymunk.batch.Buffer()

    # -- state ---------------------------------------------------------------------------------
    def set_state(self, ball_position, ball_velocity, player_positions, body_angles, player_velocities=None):
        """Teleport every object (trial placement, scenario tests). Angles in degrees."""
        self.position[0] = ball_position
        self.velocity[0] = ball_velocity
        self.position[1:] = player_positions
        self.velocity[1:] = 0.0 if player_velocities is None else player_velocities
        self.body_angle[:] = body_angles
        self.stamina[:] = self.params.stamina_max
        self.effort[:] = 1.0
        self.recovery[:] = 1.0
        self.frozen[:] = 0
        self.last_action_ok[:] = True
        self.caught_by = -1
        self.kicked_by = []
        self._build_space()

    # -- one cycle -----------------------------------------------------------------------------
    def step(self, actions: np.ndarray, rng: np.random.Generator | None) -> None:
        """Apply one sanitized action per player, ``actions[i] = (type, power, direction)``, and
        advance one cycle. ``rng=None`` means deterministic mode: no noise at all."""
        p, n = self.params, self.num_players
        if rng is None:
            draws = self._no_noise
        else:  # the same number of draws every cycle, whatever the players do
            draws = rng.random((n + 1, 6))
        self.caught_by, kicked = _actuate(
            np.ascontiguousarray(actions, dtype=np.float64),
            self.position,
            self.velocity,
            self.body_angle,
            self.stamina,
            self.effort,
            self.frozen,
            self.last_action_ok,
            self.goalies,
            self.caught_by,
            draws,
            rng is not None,
            self._scalars,
            self._kicked,
        )
        self.kicked_by = [int(i) for i in self._kicked[:kicked]]
        if _free_flight(self.position, self.velocity, self._radii, self.posts, p.goal_post_radius):
            # nothing can touch anything this cycle: p += u exactly as pymunk would, without it
            self.substeps = 0
        else:
            self._move_in_pymunk()
        velocity = self.velocity
        _recover(velocity, self.stamina, self.effort, self.recovery, self._scalars)

    def _move_in_pymunk(self) -> None:
        """Move every body by its velocity inside pymunk, which resolves the contacts; substeps fine
        enough that nothing tunnels."""
        p = self.params
        substeps = _substeps(self.position, self.velocity, self.posts, p.max_substep_distance, p.post_substep_distance)
        self.substeps = substeps
        self._io[self._native_rows, :2] = self.position[self._native_order]
        self._io[self._native_rows, 2:] = self.velocity[self._native_order]
        pymunk.batch.set_space_bodies(self.space, _POSITION_VELOCITY, self._io_batch)
        dt = 1.0 / substeps
        step = self.space.step
        for _ in range(substeps):
            step(dt)
        self._state_batch.clear()
        pymunk.batch.get_space_bodies(self.space, _POSITION_VELOCITY, self._state_batch)
        records = np.frombuffer(self._state_batch.float_buf()).reshape(-1, 4)
        self.position[self._native_order] = records[self._native_rows, :2]
        self.velocity[self._native_order] = records[self._native_rows, 2:]

    # -- derived facts -------------------------------------------------------------------------
    def ball_gaps(self) -> np.ndarray:
        """Distance from each player's surface to the ball's surface."""
        gaps = np.empty(self.num_players)
        _ball_gaps(self.position, gaps, self.params.player_size + self.params.ball_size)
        return gaps

    def kickable(self) -> np.ndarray:
        return self.ball_gaps() <= self.params.kickable_margin


# -- compiled kernels --------------------------------------------------------------------------------
_SCALARS = (
    "min_dash_power",
    "max_power",
    "max_moment",
    "dash_power_rate",
    "side_dash_rate",
    "back_dash_rate",
    "player_accel_max",
    "inertia_moment",
    "player_size",
    "ball_size",
    "kickable_margin",
    "kick_power_rate",
    "kick_rand",
    "ball_speed_max",
    "ball_decay",
    "tackle_dist",
    "tackle_back_dist",
    "tackle_width",
    "tackle_exponent",
    "tackle_cycles",
    "max_tackle_power",
    "tackle_power_rate",
    "catchable_area_l",
    "catchable_area_w",
    "catch_probability",
    "ball_accel_max",
    "ball_rand",
    "player_rand",
    "player_speed_max",
    "player_decay",
    "stamina_max",
    "recover_dec_thr",
    "recover_dec",
    "recover_min",
    "effort_dec_thr",
    "effort_dec",
    "effort_inc_thr",
    "effort_inc",
    "stamina_inc_max",
    "effort_min",
)
(
    MIN_DASH,
    MAX_POWER,
    MAX_MOMENT,
    DASH_RATE,
    SIDE_RATE,
    BACK_RATE,
    PLAYER_ACCEL,
    INERTIA,
    PLAYER_SIZE,
    BALL_SIZE,
    KICKABLE_MARGIN,
    KICK_RATE,
    KICK_RAND,
    BALL_SPEED_MAX,
    BALL_DECAY,
    TACKLE_DIST,
    TACKLE_BACK,
    TACKLE_WIDTH,
    TACKLE_EXPONENT,
    TACKLE_CYCLES,
    TACKLE_POWER,
    TACKLE_RATE,
    CATCH_LENGTH,
    CATCH_WIDTH,
    CATCH_PROBABILITY,
    BALL_ACCEL_MAX,
    BALL_RAND,
    PLAYER_RAND,
    PLAYER_SPEED_MAX,
    PLAYER_DECAY,
    STAMINA_MAX,
    RECOVER_DEC_THR,
    RECOVER_DEC,
    RECOVER_MIN,
    EFFORT_DEC_THR,
    EFFORT_DEC,
    EFFORT_INC_THR,
    EFFORT_INC,
    STAMINA_INC,
    EFFORT_MIN,
) = range(len(_SCALARS))

_DASH, _TURN, _TACKLE, _KICK, _CATCH, _NOOP = (int(t) for t in ActionType)
_POSITION_VELOCITY = pymunk.batch.BodyFields.POSITION | pymunk.batch.BodyFields.VELOCITY


@njit(cache=True)
def _ball_gaps(position, out, radii):
    for i in range(out.shape[0]):
        out[i] = (
            math.sqrt((position[i + 1, 0] - position[0, 0]) ** 2 + (position[i + 1, 1] - position[0, 1]) ** 2) - radii
        )


@njit(cache=True)
def _free_flight(position, velocity, radii, posts, post_radius):
    """When no two bodies (nor a body and a post) can meet this cycle, move them all by their
    velocity and return True; otherwise change nothing and return False."""
    count = position.shape[0]
    margin = 0.05
    speeds = np.empty(count)
    for k in range(count):
        speeds[k] = math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
    for a in range(count):
        for b in range(a + 1, count):
            gap = math.sqrt((position[a, 0] - position[b, 0]) ** 2 + (position[a, 1] - position[b, 1]) ** 2)
            if gap - radii[a] - radii[b] <= speeds[a] + speeds[b] + margin:
                return False
        for k in range(posts.shape[0]):
            gap = math.sqrt((position[a, 0] - posts[k, 0]) ** 2 + (position[a, 1] - posts[k, 1]) ** 2)
            if gap - radii[a] - post_radius <= speeds[a] + margin:
                return False
    for k in range(count):
        position[k, 0] += velocity[k, 0]
        position[k, 1] += velocity[k, 1]
    return True


@njit(cache=True)
def _substeps(position, velocity, posts, max_distance, post_distance):
    """Physics substeps for this cycle: nothing may move more than ``max_distance`` per substep,
    and a ball near a goal post no more than ``post_distance`` (a post is thinner than a player)."""
    fastest = 0.0
    for k in range(position.shape[0]):
        fastest = max(fastest, math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2))
    substeps = max(1, int(math.ceil(fastest / max_distance)))
    ball_speed = math.sqrt(velocity[0, 0] ** 2 + velocity[0, 1] ** 2)
    if ball_speed > post_distance:
        for k in range(posts.shape[0]):
            near = max(abs(posts[k, 0] - position[0, 0]), abs(posts[k, 1] - position[0, 1]))
            if near < ball_speed + 0.5:
                substeps = max(substeps, int(math.ceil(ball_speed / post_distance)))
    return substeps


@njit(cache=True)
def _actuate(
    actions,
    position,
    velocity,
    body_angle,
    stamina,
    effort,
    frozen,
    last_ok,
    goalies,
    caught_by,
    draws,
    noisy,
    c,
    kicked,
):
    """rcssserver's actuators for every player, then u = v + a, noise and speed caps.
    ``draws[k]`` are six uniform [0, 1) numbers for object k (ball first): kick noise, tackle, catch,
    movement noise; returns the goalie holding
    the ball (or -1) and how many players touched the ball (their indices in ``kicked``)."""
    n = body_angle.shape[0]
    ball_ax, ball_ay = 0.0, 0.0
    ball_x, ball_y = position[0, 0], position[0, 1]
    touched = 0
    for i in range(n):
        kind, power, direction = int(actions[i, 0]), actions[i, 1], actions[i, 2]
        ok = True
        cost = 0.0
        if frozen[i] > 0:
            frozen[i] -= 1
            last_ok[i] = kind == _NOOP
            continue
        px, py = position[i + 1, 0], position[i + 1, 1]
        r = draws[i + 1]
        if kind == _DASH:
            power = min(max(power, c[MIN_DASH]), c[MAX_POWER])
            cost = power if power >= 0 else -2.0 * power
            if cost > stamina[i]:  # not enough stamina: dash with what is left
                power = stamina[i] if power >= 0 else -stamina[i] / 2.0
                cost = stamina[i]
            dash_direction = normalize_angle(direction)
            if power < 0:  # a backward dash is a forward dash the other way
                power, dash_direction = -power, normalize_angle(dash_direction + 180.0)
            rate = dash_direction_rate(dash_direction, c[SIDE_RATE], c[BACK_RATE])
            magnitude = min(effort[i] * power * c[DASH_RATE] * rate, c[PLAYER_ACCEL])
            heading = math.radians(body_angle[i] + dash_direction)
            velocity[i + 1, 0] += magnitude * math.cos(heading)
            velocity[i + 1, 1] += magnitude * math.sin(heading)
        elif kind == _TURN:
            moment = min(max(direction, -c[MAX_MOMENT]), c[MAX_MOMENT])
            speed = math.sqrt(velocity[i + 1, 0] ** 2 + velocity[i + 1, 1] ** 2)
            body_angle[i] = normalize_angle(body_angle[i] + moment / (1.0 + c[INERTIA] * speed))
        elif kind == _KICK:
            dx, dy = ball_x - px, ball_y - py
            gap = math.sqrt(dx * dx + dy * dy) - c[PLAYER_SIZE] - c[BALL_SIZE]
            if gap <= c[KICKABLE_MARGIN] and caught_by < 0:
                power = min(max(power, 0.0), c[MAX_POWER])
                gap = max(gap, 0.0)
                dir_diff = abs(normalize_angle(math.degrees(math.atan2(dy, dx)) - body_angle[i]))
                magnitude = power * kick_effective_rate(dir_diff, gap, c[KICK_RATE], c[KICKABLE_MARGIN])
                heading = math.radians(body_angle[i] + direction)
                kx, ky = magnitude * math.cos(heading), magnitude * math.sin(heading)
                if noisy and c[KICK_RAND] > 0:
                    # rcssserver: the worse the position and the faster the ball, the noisier
                    position_rate = 0.5 + 0.25 * (dir_diff / 180.0 + gap / c[KICKABLE_MARGIN])
                    ball_speed = math.sqrt(velocity[0, 0] ** 2 + velocity[0, 1] ** 2)
                    speed_rate = 0.5 + 0.5 * ball_speed / (c[BALL_SPEED_MAX] * c[BALL_DECAY])
                    max_noise = c[KICK_RAND] * power / c[MAX_POWER] * (position_rate + speed_rate)
                    noise_length, noise_angle = r[0] * max_noise, (2.0 * r[1] - 1.0) * math.pi
                    kx += noise_length * math.cos(noise_angle)
                    ky += noise_length * math.sin(noise_angle)
                ball_ax += kx
                ball_ay += ky
                kicked[touched] = i
                touched += 1
            else:
                ok = False
        elif kind == _TACKLE:
            frozen[i] = int(c[TACKLE_CYCLES])
            dx, dy = ball_x - px, ball_y - py
            body = math.radians(body_angle[i])
            along = dx * math.cos(body) + dy * math.sin(body)
            across = -dx * math.sin(body) + dy * math.cos(body)
            reach = c[TACKLE_DIST] if along > 0 else c[TACKLE_BACK]
            fail = 1.0
            if reach > 0:
                exponent = c[TACKLE_EXPONENT]
                fail = (abs(along) / reach) ** exponent + (abs(across) / c[TACKLE_WIDTH]) ** exponent
            # deterministic mode: a tackle succeeds when it is more likely than not
            ok = fail < 1.0 and (r[2] >= fail if noisy else fail < 0.5)
            if ok and caught_by < 0:
                magnitude = c[TACKLE_POWER] * c[TACKLE_RATE] * (1.0 - 0.5 * abs(direction) / 180.0)
                heading = math.radians(body_angle[i] + direction)
                ball_ax += magnitude * math.cos(heading)
                ball_ay += magnitude * math.sin(heading)
                kicked[touched] = i
                touched += 1
        elif kind == _CATCH:
            ok = False
            if goalies[i]:
                dx, dy = ball_x - px, ball_y - py
                heading = math.radians(body_angle[i] + direction)
                along = dx * math.cos(heading) + dy * math.sin(heading)
                across = -dx * math.sin(heading) + dy * math.cos(heading)
                if 0.0 <= along <= c[CATCH_LENGTH] and abs(across) <= c[CATCH_WIDTH] / 2:
                    ok = (r[3] < c[CATCH_PROBABILITY]) if noisy else c[CATCH_PROBABILITY] > 0
                if ok:
                    caught_by = i
                    kicked[touched] = i
                    touched += 1
        last_ok[i] = ok
        stamina[i] -= cost
    # the ball: accel clipped, then u = v + a (rcssserver's MPObject::_inc)
    accel = math.sqrt(ball_ax * ball_ax + ball_ay * ball_ay)
    if accel > c[BALL_ACCEL_MAX]:
        ball_ax *= c[BALL_ACCEL_MAX] / accel
        ball_ay *= c[BALL_ACCEL_MAX] / accel
    velocity[0, 0] += ball_ax
    velocity[0, 1] += ball_ay
    for k in range(n + 1):
        limit = c[BALL_SPEED_MAX] if k == 0 else c[PLAYER_SPEED_MAX]
        rand = c[BALL_RAND] if k == 0 else c[PLAYER_RAND]
        speed = math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
        if noisy and rand > 0:  # rcssserver: uniform noise up to rand * speed on each axis
            velocity[k, 0] += (2.0 * draws[k, 4] - 1.0) * rand * speed
            velocity[k, 1] += (2.0 * draws[k, 5] - 1.0) * rand * speed
            speed = math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
        if speed > limit:
            velocity[k, 0] *= limit / speed
            velocity[k, 1] *= limit / speed
    if caught_by >= 0:  # the goalie holds the ball: it moves with the goalie
        velocity[0, 0], velocity[0, 1] = velocity[caught_by + 1, 0], velocity[caught_by + 1, 1]
    return caught_by, touched


@njit(cache=True)
def _recover(velocity, stamina, effort, recovery, c):
    """Decay once a cycle, and rcssserver's stamina recovery (updateStamina)."""
    velocity[0, 0] *= c[BALL_DECAY]
    velocity[0, 1] *= c[BALL_DECAY]
    for i in range(stamina.shape[0]):
        velocity[i + 1, 0] *= c[PLAYER_DECAY]
        velocity[i + 1, 1] *= c[PLAYER_DECAY]
        if stamina[i] <= c[RECOVER_DEC_THR] * c[STAMINA_MAX]:
            recovery[i] = max(c[RECOVER_MIN], recovery[i] - c[RECOVER_DEC])
        if stamina[i] <= c[EFFORT_DEC_THR] * c[STAMINA_MAX]:
            effort[i] = max(c[EFFORT_MIN], effort[i] - c[EFFORT_DEC])
        if stamina[i] >= c[EFFORT_INC_THR] * c[STAMINA_MAX]:
            effort[i] = min(1.0, effort[i] + c[EFFORT_INC])
        stamina[i] = min(c[STAMINA_MAX], stamina[i] + recovery[i] * c[STAMINA_INC])
