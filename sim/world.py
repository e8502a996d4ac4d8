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

from sim.actions import ActionType
from sim.params import ServerParams

BALL_COLLISION, PLAYER_COLLISION, POST_COLLISION = 1, 2, 3


def normalize_angle(degrees: float) -> float:
    """Map an angle to (-180, 180]."""
    degrees = math.fmod(degrees, 360.0)
    if degrees > 180.0:
        degrees -= 360.0
    elif degrees <= -180.0:
        degrees += 360.0
    return degrees


def dash_direction_rate(direction: float, params: ServerParams) -> float:
    """rcssserver's dash efficiency by direction: 1 straight ahead, side_dash_rate at +-90 degrees,
    back_dash_rate straight behind, linear in between."""
    magnitude = abs(direction)
    if magnitude > 90.0:
        return params.back_dash_rate - (params.back_dash_rate - params.side_dash_rate) * (
            1.0 - (magnitude - 90.0) / 90.0
        )
    return params.side_dash_rate + (1.0 - params.side_dash_rate) * (1.0 - magnitude / 90.0)


def kick_effective_rate(dir_diff: float, gap: float, params: ServerParams) -> float:
    """Fraction of ``power * kick_power_rate`` that reaches the ball (rcssserver's kick equation):
    ``dir_diff`` is the angle between body and ball, ``gap`` the distance between the surfaces."""
    return params.kick_power_rate * (
        1.0 - 0.25 * abs(dir_diff) / 180.0 - 0.25 * gap / params.kickable_margin
    )


class World:
    """Ball, players and goal posts; ``step`` applies one command per player and advances a cycle."""

    def __init__(self, params: ServerParams, num_players: int, goalies: tuple[bool, ...] | None = None):
        self.params = params
        self.num_players = num_players
        self.goalies = np.array(goalies if goalies is not None else [False] * num_players, dtype=bool)
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.damping = 1.0  # decay is applied once per cycle, by hand, as rcssserver does
        self.bodies: list[pymunk.Body] = []
        ball = pymunk.Body(params.ball_mass, pymunk.moment_for_circle(params.ball_mass, 0, params.ball_size))
        shape = pymunk.Circle(ball, params.ball_size)
        shape.elasticity, shape.friction, shape.collision_type = params.ball_elasticity, 0.0, BALL_COLLISION
        self.space.add(ball, shape)
        self.bodies.append(ball)
        for _ in range(num_players):
            body = pymunk.Body(params.player_mass, float("inf"))  # orientation is ours, not pymunk's
            shape = pymunk.Circle(body, params.player_size)
            shape.elasticity, shape.friction, shape.collision_type = 0.2, 0.0, PLAYER_COLLISION
            self.space.add(body, shape)
            self.bodies.append(body)
        half_length, half_goal = params.pitch_length / 2, params.goal_width / 2
        self.posts = np.array(
            [[sx * half_length, sy * half_goal] for sx in (-1, 1) for sy in (-1, 1)], dtype=np.float64
        )
        for x, y in self.posts:
            post = pymunk.Circle(self.space.static_body, params.goal_post_radius, (x, y))
            post.elasticity, post.collision_type = 0.6, POST_COLLISION
            self.space.add(post)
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
        for body, position in zip(self.bodies, self.position, strict=True):
            body.position = (float(position[0]), float(position[1]))
            body.velocity = (0.0, 0.0)
        self.space.reindex_shapes_for_body(self.bodies[0])

    # -- one cycle -----------------------------------------------------------------------------
    def step(self, actions: np.ndarray, rng: np.random.Generator | None) -> None:
        """Apply one sanitized action per player, ``actions[i] = (type, power, direction)``, and
        advance one cycle. ``rng=None`` means deterministic mode: no noise at all."""
        p = self.params
        position, velocity, angle = self.position, self.velocity, self.body_angle
        ball_accel_x = ball_accel_y = 0.0
        accel = np.zeros((self.num_players, 2))
        dash_cost = np.zeros(self.num_players)
        self.kicked_by = []
        ball_x, ball_y = position[0]
        for i in range(self.num_players):
            kind, power, direction = int(actions[i, 0]), float(actions[i, 1]), float(actions[i, 2])
            ok = True
            if self.frozen[i] > 0:
                self.frozen[i] -= 1
                self.last_action_ok[i] = kind == ActionType.NOOP
                continue
            px, py = position[i + 1]
            if kind == ActionType.DASH:
                power = min(max(power, p.min_dash_power), p.max_power)
                cost = power if power >= 0 else -2.0 * power
                if cost > self.stamina[i]:  # not enough stamina: dash with what is left
                    power = self.stamina[i] if power >= 0 else -self.stamina[i] / 2.0
                    cost = self.stamina[i]
                dash_cost[i] = cost
                dash_direction = normalize_angle(direction)
                if power < 0:  # a backward dash is a forward dash the other way
                    power, dash_direction = -power, normalize_angle(dash_direction + 180.0)
                rate = dash_direction_rate(dash_direction, p)
                magnitude = self.effort[i] * power * p.dash_power_rate * rate
                magnitude = min(magnitude, p.player_accel_max)
                heading = math.radians(angle[i] + dash_direction)
                accel[i] = magnitude * math.cos(heading), magnitude * math.sin(heading)
            elif kind == ActionType.TURN:
                moment = min(max(direction, -p.max_moment), p.max_moment)
                speed = math.hypot(velocity[i + 1, 0], velocity[i + 1, 1])
                angle[i] = normalize_angle(angle[i] + moment / (1.0 + p.inertia_moment * speed))
            elif kind == ActionType.KICK:
                dx, dy = ball_x - px, ball_y - py
                gap = math.hypot(dx, dy) - p.player_size - p.ball_size
                if gap <= p.kickable_margin and self.caught_by < 0:
                    power = min(max(power, 0.0), p.max_power)
                    dir_diff = normalize_angle(math.degrees(math.atan2(dy, dx)) - angle[i])
                    magnitude = power * kick_effective_rate(dir_diff, max(gap, 0.0), p)
                    heading = math.radians(angle[i] + direction)
                    kx, ky = magnitude * math.cos(heading), magnitude * math.sin(heading)
                    if rng is not None and p.kick_rand > 0:
                        # rcssserver: the worse the position and the faster the ball, the noisier
                        position_rate = 0.5 + 0.25 * (abs(dir_diff) / 180.0 + max(gap, 0.0) / p.kickable_margin)
                        ball_speed = math.hypot(velocity[0, 0], velocity[0, 1])
                        speed_rate = 0.5 + 0.5 * ball_speed / (p.ball_speed_max * p.ball_decay)
                        max_noise = p.kick_rand * power / p.max_power * (position_rate + speed_rate)
                        noise_length, noise_angle = rng.uniform(0.0, max_noise), rng.uniform(-math.pi, math.pi)
                        kx += noise_length * math.cos(noise_angle)
                        ky += noise_length * math.sin(noise_angle)
                    ball_accel_x += kx
                    ball_accel_y += ky
                    self.kicked_by.append(i)
                else:
                    ok = False
            elif kind == ActionType.TACKLE:
                self.frozen[i] = p.tackle_cycles
                dx, dy = ball_x - px, ball_y - py
                body = math.radians(angle[i])
                along = dx * math.cos(body) + dy * math.sin(body)
                across = -dx * math.sin(body) + dy * math.cos(body)
                reach = p.tackle_dist if along > 0 else p.tackle_back_dist
                if reach > 0:
                    fail = (abs(along) / reach) ** p.tackle_exponent + (abs(across) / p.tackle_width) ** (
                        p.tackle_exponent
                    )
                else:
                    fail = 1.0
                draw = rng.uniform() if rng is not None else 0.5
                ok = fail < 1.0 and (draw >= fail if rng is not None else fail < 0.5)
                if ok and self.caught_by < 0:
                    magnitude = p.max_tackle_power * p.tackle_power_rate * (1.0 - 0.5 * abs(direction) / 180.0)
                    heading = math.radians(angle[i] + direction)
                    ball_accel_x += magnitude * math.cos(heading)
                    ball_accel_y += magnitude * math.sin(heading)
                    self.kicked_by.append(i)
            elif kind == ActionType.CATCH:
                ok = False
                if self.goalies[i]:
                    dx, dy = ball_x - px, ball_y - py
                    heading = math.radians(angle[i] + direction)
                    along = dx * math.cos(heading) + dy * math.sin(heading)
                    across = -dx * math.sin(heading) + dy * math.cos(heading)
                    inside = 0.0 <= along <= p.catchable_area_l and abs(across) <= p.catchable_area_w / 2
                    if inside:
                        draw = rng.uniform() if rng is not None else 0.0
                        ok = draw < p.catch_probability
                    if ok:
                        self.caught_by = i
                        self.kicked_by.append(i)
            self.last_action_ok[i] = ok

        # velocities: u = v + a, clipped, with noise (rcssserver's MPObject::_inc)
        ball_accel = math.hypot(ball_accel_x, ball_accel_y)
        if ball_accel > p.ball_accel_max:
            scale = p.ball_accel_max / ball_accel
            ball_accel_x, ball_accel_y = ball_accel_x * scale, ball_accel_y * scale
        velocity[0, 0] += ball_accel_x
        velocity[0, 1] += ball_accel_y
        velocity[1:] += accel
        if rng is not None:
            rates = np.empty(self.num_players + 1)
            rates[0], rates[1:] = p.ball_rand, p.player_rand
            speeds = np.hypot(velocity[:, 0], velocity[:, 1])
            velocity += rng.uniform(-1.0, 1.0, size=velocity.shape) * (rates * speeds)[:, None]
        speeds = np.hypot(velocity[:, 0], velocity[:, 1])
        limits = np.full(self.num_players + 1, p.player_speed_max)
        limits[0] = p.ball_speed_max
        too_fast = speeds > limits
        if too_fast.any():
            velocity[too_fast] *= (limits[too_fast] / speeds[too_fast])[:, None]
            speeds = np.minimum(speeds, limits)
        if self.caught_by >= 0:  # the goalie holds the ball: it moves with the goalie
            velocity[0] = velocity[self.caught_by + 1]

        # move inside pymunk, fine enough that nothing tunnels
        substeps = max(1, math.ceil(float(speeds.max()) / p.max_substep_distance))
        self.substeps = substeps
        for body, v in zip(self.bodies, velocity, strict=True):
            body.velocity = (float(v[0]), float(v[1]))
        dt = 1.0 / substeps
        for _ in range(substeps):
            self.space.step(dt)
        for index, body in enumerate(self.bodies):
            x, y = body.position
            vx, vy = body.velocity
            position[index] = x, y
            velocity[index] = vx, vy
        velocity[0] *= p.ball_decay
        velocity[1:] *= p.player_decay

        # stamina (rcssserver's updateStamina, once a cycle)
        self.stamina -= dash_cost
        threshold = p.stamina_max
        low_recovery = self.stamina <= p.recover_dec_thr * threshold
        self.recovery[low_recovery] = np.maximum(p.recover_min, self.recovery[low_recovery] - p.recover_dec)
        low_effort = self.stamina <= p.effort_dec_thr * threshold
        self.effort[low_effort] = np.maximum(p.effort_min, self.effort[low_effort] - p.effort_dec)
        high_effort = self.stamina >= p.effort_inc_thr * threshold
        self.effort[high_effort] = np.minimum(1.0, self.effort[high_effort] + p.effort_inc)
        self.stamina = np.minimum(p.stamina_max, self.stamina + self.recovery * p.stamina_inc_max)

    # -- derived facts -------------------------------------------------------------------------
    def ball_gaps(self) -> np.ndarray:
        """Distance from each player's surface to the ball's surface."""
        delta = self.position[1:] - self.position[0]
        return np.hypot(delta[:, 0], delta[:, 1]) - self.params.player_size - self.params.ball_size

    def kickable(self) -> np.ndarray:
        return self.ball_gaps() <= self.params.kickable_margin

    def collisions(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per player: touching the ball, touching another player, touching a post."""
        p, tolerance = self.params, 0.02
        players = self.position[1:]
        with_ball = self.ball_gaps() <= tolerance
        delta = players[:, None, :] - players[None, :, :]
        distance = np.hypot(delta[..., 0], delta[..., 1])
        np.fill_diagonal(distance, np.inf)
        with_player = (distance <= 2 * p.player_size + tolerance).any(axis=1)
        post_delta = players[:, None, :] - self.posts[None, :, :]
        post_distance = np.hypot(post_delta[..., 0], post_delta[..., 1])
        with_post = (post_distance <= p.player_size + p.goal_post_radius + tolerance).any(axis=1)
        return with_ball, with_player, with_post
