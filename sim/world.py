"""The physical world: rcssserver 15's per-cycle rules, with pymunk finding the overlaps.

One ``step`` is one 100 ms cycle, the order of rcssserver's ``Stadium::step`` (src/stadium.cpp):

1. each player's command becomes an acceleration (dash, kick, tackle push the player or the ball),
   a turn changes the body angle at once, a catch moves the goalie (``Player::dash``, ``turn``,
   ``kick``, ``tackle``, ``goalieCatch`` in src/player.cpp);
2. every object moves (``MPObject::_inc``, src/object.cpp): the acceleration is clipped to
   ``*_accel_max``, ``u = v + a`` clipped to ``*_speed_max``, polar noise is added, a goal post in
   the way reflects the object, ``p += u``, and the velocity decays, ``v = decay * u``;
3. the overlaps left at the end of the move are resolved (``Stadium::collisions``): pymunk's space
   finds which circles overlap, and each overlapping pair is moved apart about its midpoint; up to
   ten passes, and every object that collided has its velocity multiplied by -0.1, once;
4. stamina, effort and recovery are updated (``Player::updateStamina``), the catch ban counts down.

There are no substeps: as in rcssserver a fast ball can pass through a player between two cycles.
Velocities are in metres per cycle. Object 0 is the ball; objects 1..n are the players in seat order.
The rules, their sources and their tests are listed in docs/FIDELITY.md.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch
from numba import njit

from sim.actions import ActionType
from sim.params import ServerParams

BALL_COLLISION, PLAYER_COLLISION = 1, 2
#: rcssserver's EPS (src/utility.h): the extra gap left between two objects moved apart
EPS = 1.0e-10
#: uniform draws per object and cycle: turn noise, kick or tackle noise (2), tackle success,
#: catch success, movement noise (2)
DRAWS = 7
_TURN_DRAW, _KICK_R, _KICK_ANGLE, _TACKLE_DRAW, _CATCH_DRAW, _MOVE_R, _MOVE_ANGLE = range(DRAWS)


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
    """rcssserver's dash efficiency by direction (``Player::dash``): 1 straight ahead, side_dash_rate
    at +-90 degrees, back_dash_rate straight behind, linear in between, bounded to [0, 1]. The
    direction is the one the command gave, before a negative power turns the push around."""
    magnitude = abs(direction)
    if magnitude > 90.0:
        rate = back_dash_rate - (back_dash_rate - side_dash_rate) * (1.0 - (magnitude - 90.0) / 90.0)
    else:
        rate = side_dash_rate + (1.0 - side_dash_rate) * (1.0 - magnitude / 90.0)
    return min(max(rate, 0.0), 1.0)


@njit(cache=True)
def kick_effective_rate(dir_diff: float, gap: float, kick_power_rate: float, kickable_margin: float) -> float:
    """Fraction of ``power`` that reaches the ball (``Player::kick``): ``dir_diff`` is the angle
    between body and ball, ``gap`` the distance between the surfaces, negative when the ball is
    inside the player (rcssserver does not bound it, so such a kick is stronger)."""
    return kick_power_rate * (1.0 - 0.25 * abs(dir_diff) / 180.0 - 0.25 * gap / kickable_margin)


class World:
    """Ball, players and goal posts; ``step`` executes one server command per player and advances a
    cycle."""

    def __init__(self, params: ServerParams, num_players: int, goalies: tuple[bool, ...] | None = None):
        self.params = params
        self.num_players = num_players
        self.goalies = np.array(goalies if goalies is not None else [False] * num_players, dtype=bool)
        half_length, half_goal = params.pitch_length / 2, params.goal_width / 2
        #: the goal posts as landmarks (the goal mouth's corners)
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
        #: cycles whose commands a player still ignores after a tackle
        self.frozen = np.zeros(num_players, dtype=np.int64)
        #: cycles the goalie still cannot catch after a catch attempt
        self.catch_ban = np.zeros(num_players, dtype=np.int64)
        self.last_action_ok = np.ones(num_players, dtype=bool)
        self.caught_by = -1  # player index holding the ball after a catch, or -1
        self.kicked_by: list[int] = []  # players that kicked, tackled or caught the ball in the last cycle
        #: players whose circle overlapped the ball's at the end of the last cycle (a touch for the referee)
        self.collided_with_ball: list[int] = []
        self.collision_passes = 0  # overlap-resolution passes in the last cycle (0: nothing overlapped)
        self._no_noise = np.zeros((count, DRAWS))
        self._kicked = np.zeros(num_players, dtype=np.int64)
        self._accel = np.zeros((count, 2))
        self._collided = np.zeros(count, dtype=np.bool_)
        self._scalars = np.array([getattr(params, name) for name in _SCALARS], dtype=np.float64)
        self._radii = np.full(count, params.player_size)
        self._radii[0] = params.ball_size
        self._pairs = np.zeros((count * (count - 1) // 2, 2), dtype=np.int64)
        self._make_buffers()
        self._build_space()

    def _make_buffers(self) -> None:
        """The bulk-access buffers of pymunk.batch, made once per world (a ``pymunk.batch.Buffer``
        allocates C arrays that nothing ever frees)."""
        self._io = np.zeros((self.num_players + 1, 4))  # x, y, vx, vy per pymunk body (velocities stay 0)
        self._io_batch = pymunk.batch.Buffer()
        self._io_batch.set_float_buf(self._io.ravel())
        self._ids = pymunk.batch.Buffer()

    #: what ``_build_space`` and ``_make_buffers`` make (pymunk's and cffi's objects, which do not pickle)
    _UNPICKLED = ("space", "bodies", "_index_of_shape", "_contacts", "_io", "_io_batch", "_ids")

    def __getstate__(self) -> dict:
        """Everything but the pymunk space and its buffers, which hold no state between cycles
        (``overlaps`` sets every body's position before it looks): a copy rebuilds them."""
        return {key: value for key, value in self.__dict__.items() if key not in self._UNPICKLED}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._make_buffers()
        self._build_space()

    def _build_space(self) -> None:
        """The pymunk space of the ball's and the players' circles, which finds the overlaps at
        the end of a cycle (its contacts are recorded, never solved: the rule is rcssserver's). One
        space serves every trial of the world: ``overlaps`` sets every body's position (at rest)
        before it looks and returns the pairs in one canonical order, so nothing of an earlier
        trial shows in a later one, and a trial still depends on its seed alone. (A fresh space per
        trial kept about 26 bytes of C memory per trial that pymunk never gave back.)"""
        params, num_players = self.params, self.num_players
        self.space = pymunk.Space()
        self.bodies: list[pymunk.Body] = []
        self._index_of_shape: dict[pymunk.Shape, int] = {}
        for index in range(num_players + 1):
            radius = params.ball_size if index == 0 else params.player_size
            body = pymunk.Body(1.0, float("inf"))  # moved by hand: pymunk never integrates it
            body.position = (float(self.position[index, 0]), float(self.position[index, 1]))
            # a hair larger than the object, so pymunk reports every pair the server's strict test
            # (distance^2 < (r_a + r_b)^2, ``_overlapping``) could call overlapping, touching ones too
            shape = pymunk.Circle(body, radius + _DETECTION_MARGIN)
            shape.collision_type = BALL_COLLISION if index == 0 else PLAYER_COLLISION
            self.space.add(body, shape)
            self.bodies.append(body)
            self._index_of_shape[shape] = index
        self._contacts: list[tuple[int, int]] = []
        self.space.on_collision(pre_solve=self._record_contact)
        # bulk access to pymunk's bodies (pymunk.batch), in pymunk's own order of bodies
        self._ids.clear()
        pymunk.batch.get_space_bodies(self.space, pymunk.batch.BodyFields.BODY_ID, self._ids)
        native_ids = np.frombuffer(self._ids.int_buf(), dtype=np.int64)
        index_of = {body.id: index for index, body in enumerate(self.bodies)}
        self._native_order = np.array([index_of[int(i)] for i in native_ids], dtype=np.int64)

    def _record_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        a, b = arbiter.shapes
        self._contacts.append((self._index_of_shape[a], self._index_of_shape[b]))
        arbiter.process_collision = False  # found, not solved: the resolution is rcssserver's

    def overlaps(self) -> list[tuple[int, int]]:
        """The pairs of objects whose circles overlap now (lower index first), in rcssserver's
        order (``Stadium::collisions``: the ball with each player, then player pairs ``i < j``):
        pymunk finds the contacts, the server's test (distance^2 < (r_a + r_b)^2) decides."""
        self._io[:, :2] = self.position[self._native_order]
        pymunk.batch.set_space_bodies(self.space, _POSITION_VELOCITY, self._io_batch)
        self._contacts.clear()
        self.space.step(1.0)  # zero velocities: nothing moves, the contacts are detected
        position, radii = self.position, self._radii
        return sorted((min(a, b), max(a, b)) for a, b in self._contacts if _overlapping(position, radii, a, b))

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
        self.catch_ban[:] = 0
        self.last_action_ok[:] = True
        self.caught_by = -1
        self.kicked_by = []
        self.collided_with_ball = []
        self.collision_passes = 0

    # -- one cycle -----------------------------------------------------------------------------
    def step(self, actions: np.ndarray, rng: np.random.Generator | None) -> None:
        """Execute one server command per player, ``actions[i] = (type, power, direction)`` with
        rcssserver's meaning (TURN's direction is the moment), and advance one cycle.
        ``rng=None`` means deterministic mode: no noise at all."""
        draws = self.draws(rng)
        self.actuate(actions, draws, rng is not None)
        self.advance(draws, rng is not None)

    def draws(self, rng: np.random.Generator | None) -> np.ndarray:
        """The cycle's uniform numbers, ``DRAWS`` per object (zeros without ``rng``): the same
        number of draws every cycle, whatever the players do."""
        return self._no_noise if rng is None else rng.random((self.num_players + 1, DRAWS))

    def actuate(self, actions: np.ndarray, draws: np.ndarray, noisy: bool) -> None:
        """The first half of ``step``: every player's command takes effect (rcssserver executes a
        command when it arrives, before the cycle's movement): accelerations, turns, catches.
        ``kicked_by`` and ``caught_by`` say who touched the ball."""
        if type(actions) is not np.ndarray or actions.dtype != np.float64 or not actions.flags.c_contiguous:
            actions = np.ascontiguousarray(actions, dtype=np.float64)
        caught_by, kicked, catch_now = _actuate(
            actions,
            self.position,
            self.velocity,
            self._accel,
            self.body_angle,
            self.stamina,
            self.effort,
            self.frozen,
            self.catch_ban,
            self.last_action_ok,
            self.goalies,
            self.caught_by,
            draws,
            noisy,
            self._scalars,
            self._kicked,
        )
        self.caught_by = caught_by
        self.kicked_by = self._kicked[:kicked].tolist() if kicked else []
        if catch_now:  # Stadium::ballCaught resolves the overlaps right after the goalie moved
            self._resolve_collisions()

    def advance(self, draws: np.ndarray, noisy: bool, move: bool = True) -> None:
        """The second half of ``step``: movement (unless ``move`` is False, as before a kick-off,
        when rcssserver only turns the players), the overlaps resolved, stamina recovered."""
        if move:
            _move(self.position, self.velocity, self._accel, self._radii, draws, noisy, self._scalars)
            if _may_overlap(self.position, self._radii):
                self.collided_with_ball = self._resolve_collisions()
            else:  # nothing near anything: no pass at all
                self.collided_with_ball, self.collision_passes = [], 0
        else:
            self._accel[:] = 0.0
            self.collided_with_ball, self.collision_passes = [], 0
        _recover(self.stamina, self.effort, self.recovery, self.catch_ban, self._scalars)

    def _resolve_collisions(self) -> list[int]:
        """rcssserver's ``Stadium::collisions``: up to ten passes, each moving every overlapping pair
        apart; then the velocity of every object that collided times -0.1. Returns the players that
        overlapped the ball."""
        passes = 0
        touched: set[int] = set()
        collided = False
        position, radii = self.position, self._radii
        # pymunk is asked when two bounding boxes overlap; after a pass, only when the server's own
        # test still finds an overlap (pairs just moved apart touch, their boxes always overlap)
        while passes < _COLLISION_PASSES and (
            _may_overlap(position, radii) if passes == 0 else _any_overlapping(position, radii)
        ):
            # every pair, the catching goalie and the ball included: HFO's server never holds the
            # ball at the goalie's side (Stadium::incMovableObjects does only in free-kick modes)
            pairs = self.overlaps()
            passes += 1
            if not pairs:
                break
            touched.update(b - 1 for a, b in pairs if a == 0)
            self._pairs[: len(pairs)] = pairs
            _separate(position, radii, self._pairs, len(pairs), self._collided)
            collided = True
        self.collision_passes = passes
        if collided:
            self.velocity[self._collided] *= -0.1
            self._collided[:] = False
        return sorted(touched)

    def server_commands(self, actions: np.ndarray) -> np.ndarray:
        """The server commands HFO's API sends for sanitized HFO actions in the state now (see
        ``sim.actions.server_commands``); a new array."""
        out = np.array(actions, dtype=np.float64)
        _hfo_commands(out, self.position, self.velocity, self.body_angle, self.stamina, self.effort, self._scalars)
        return out

    # -- derived facts -------------------------------------------------------------------------
    def ball_gaps(self) -> np.ndarray:
        """Distance from each player's surface to the ball's surface."""
        gaps = np.empty(self.num_players)
        _ball_gaps(self.position, gaps, self.params.player_size + self.params.ball_size)
        return gaps

    def kickable(self) -> np.ndarray:
        return self.ball_gaps() <= self.params.kickable_margin


# -- compiled kernels --------------------------------------------------------------------------------
_COLLISION_PASSES = 10  # Stadium::collisions' max_loop
_DETECTION_MARGIN = 1.0e-6  # metres added to pymunk's circles (see World._build_space)
_SCALARS = (
    "min_dash_power",
    "max_power",
    "min_power",
    "max_moment",
    "dash_power_rate",
    "side_dash_rate",
    "back_dash_rate",
    "dash_angle_step",
    "extra_stamina",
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
    "max_back_tackle_power",
    "tackle_power_rate",
    "tackle_rand_factor",
    "catchable_area_l",
    "catchable_area_w",
    "catch_probability",
    "catch_ban_cycle",
    "ball_accel_max",
    "ball_rand",
    "player_rand",
    "player_speed_max",
    "player_decay",
    "pitch_length",
    "goal_width",
    "goal_post_radius",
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
    MIN_POWER,
    MAX_MOMENT,
    DASH_RATE,
    SIDE_RATE,
    BACK_RATE,
    DASH_STEP,
    EXTRA_STAMINA,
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
    TACKLE_BACK_POWER,
    TACKLE_RATE,
    TACKLE_RAND_FACTOR,
    CATCH_LENGTH,
    CATCH_WIDTH,
    CATCH_PROBABILITY,
    CATCH_BAN,
    BALL_ACCEL_MAX,
    BALL_RAND,
    PLAYER_RAND,
    PLAYER_SPEED_MAX,
    PLAYER_DECAY,
    PITCH_LENGTH,
    GOAL_WIDTH,
    POST_RADIUS,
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
def _overlapping(position, radii, a, b):
    """rcssserver's overlap test of two objects (``Stadium::collisions``)."""
    dx, dy = position[a, 0] - position[b, 0], position[a, 1] - position[b, 1]
    return dx * dx + dy * dy < (radii[a] + radii[b]) ** 2


@njit(cache=True)
def _any_overlapping(position, radii):
    """Whether any two objects overlap by rcssserver's test."""
    count = position.shape[0]
    for a in range(count):
        for b in range(a + 1, count):
            if _overlapping(position, radii, a, b):
                return True
    return False


@njit(cache=True)
def _may_overlap(position, radii):
    """Whether any two objects' bounding boxes overlap (pymunk is asked only then)."""
    count = position.shape[0]
    for a in range(count):
        for b in range(a + 1, count):
            reach = radii[a] + radii[b] + 2 * _DETECTION_MARGIN
            if abs(position[a, 0] - position[b, 0]) < reach and abs(position[a, 1] - position[b, 1]) < reach:
                return True
    return False


@njit(cache=True)
def _separate(position, radii, pairs, count, collided):
    """One pass of rcssserver's overlap resolution (``Stadium::calcCollisionPos``): each pair is
    pushed apart about its midpoint to just over the sum of the radii (growing by 0.01% until it
    is); an object in several pairs goes to the mean of its positions (``moveToCollisionPos``)."""
    total = np.zeros_like(position)
    seen = np.zeros(position.shape[0], dtype=np.int64)
    for k in range(count):
        a, b = pairs[k, 0], pairs[k, 1]
        reach = radii[a] + radii[b]
        mid_x = (position[a, 0] + position[b, 0]) / 2.0
        mid_y = (position[a, 1] + position[b, 1]) / 2.0
        ax, ay = position[a, 0] - mid_x, position[a, 1] - mid_y
        bx, by = position[b, 0] - mid_x, position[b, 1] - mid_y
        half = reach / 2.0 + EPS
        if (position[a, 0] == position[b, 0] and position[a, 1] == position[b, 1]) or (
            math.sqrt(ax * ax + ay * ay) < EPS and math.sqrt(bx * bx + by * by) < EPS
        ):
            # on top of each other: rcssserver picks a random direction; Touchline separates
            # them along x (the lower index towards -x) so that the engine stays deterministic
            ax, ay, bx, by = -half, 0.0, half, 0.0
        else:
            scale = half / max(math.sqrt(ax * ax + ay * ay), EPS)
            ax, ay = ax * scale, ay * scale
            scale = half / max(math.sqrt(bx * bx + by * by), EPS)
            bx, by = bx * scale, by * scale
        grow = 0
        while (ax - bx) ** 2 + (ay - by) ** 2 < reach * reach and grow < 10:
            ax, ay, bx, by = ax * 1.0001, ay * 1.0001, bx * 1.0001, by * 1.0001
            grow += 1
        total[a, 0] += mid_x + ax
        total[a, 1] += mid_y + ay
        total[b, 0] += mid_x + bx
        total[b, 1] += mid_y + by
        seen[a] += 1
        seen[b] += 1
    for k in range(position.shape[0]):
        if seen[k] > 0:
            position[k, 0] = total[k, 0] / seen[k]
            position[k, 1] = total[k, 1] / seen[k]
            collided[k] = True


@njit(cache=True)
def _nearest_post(x, y, c):
    """The centre of the goal post nearest to (x, y) by quadrant (rcssserver's ``nearestPost``):
    each post is a circle just outside the goal mouth's corner, at (+-(52.5 - r), +-(7.01 + r))."""
    px = c[PITCH_LENGTH] / 2.0 - c[POST_RADIUS]
    py = c[GOAL_WIDTH] / 2.0 + c[POST_RADIUS]
    return (px if x > 0 else -px), (py if y > 0 else -py)


@njit(cache=True)
def _segment_hits_circle(bx, by, ex, ey, cx, cy, radius):
    """Where the move from (bx, by) to (ex, ey) first enters the circle, as rcssserver's
    ``intersect`` (src/object.cpp) decides it: no hit when the move is too short to reach the
    circle, when the line misses or grazes it, when neither crossing lies on the move, or when the
    move starts on the circle and leaves it. Returns (hit, x, y)."""
    if bx == ex and by == ey:
        return False, 0.0, 0.0
    dx, dy = ex - bx, ey - by
    fx, fy = bx - cx, by - cy
    if math.sqrt(dx * dx + dy * dy) < math.sqrt(fx * fx + fy * fy) - radius:
        return False, 0.0, 0.0
    a = dx * dx + dy * dy
    half_b = fx * dx + fy * dy
    discriminant = half_b * half_b - a * (fx * fx + fy * fy - radius * radius)
    if discriminant <= 0.0:
        return False, 0.0, 0.0
    root = math.sqrt(discriminant)
    t1, t2 = (-half_b - root) / a, (-half_b + root) / a
    first_on, second_on = 0.0 <= t1 <= 1.0, 0.0 <= t2 <= 1.0
    if not first_on and not second_on:
        return False, 0.0, 0.0
    t, other_on = (t1, second_on) if first_on else (t2, False)
    if t == 0.0 and not other_on:
        return False, 0.0, 0.0  # touching the circle and moving away
    return True, bx + t * dx, by + t * dy


@njit(cache=True)
def _post_bounce(position, velocity, k, radius, c):
    """rcssserver's goal posts for object k (``MPObject::_inc``): an object found inside a post is
    put on its rim and its velocity mirrored; a move that enters a post is reflected there, the
    rest of the move mirrored about the post's normal, the speed kept. Returns where the move ends."""
    x, y = position[k, 0], position[k, 1]
    reach = c[POST_RADIUS] + radius
    cx, cy = _nearest_post(x, y, c)
    guard = 0
    while math.sqrt((x - cx) ** 2 + (y - cy) ** 2) < reach and guard < 100:
        guard += 1
        dx, dy = x - cx, y - cy
        distance = math.sqrt(dx * dx + dy * dy)
        if distance == 0.0:  # rcssserver: a random direction; Touchline: straight out along x
            dx, dy = reach, 0.0
        else:
            dx, dy = dx * reach / distance, dy * reach / distance
        x, y = cx + dx, cy + dy
        while math.sqrt((x - cx) ** 2 + (y - cy) ** 2) < reach:
            dx, dy = dx * 1.01, dy * 1.01
            x, y = cx + dx, cy + dy
        vx, vy = velocity[k, 0], velocity[k, 1]
        if vx != 0.0 or vy != 0.0:
            nx, ny = cx - x, cy - y
            norm = math.sqrt(nx * nx + ny * ny)
            nx, ny = nx / norm, ny / norm
            along = vx * nx + vy * ny
            velocity[k, 0], velocity[k, 1] = vx - 2.0 * along * nx, vy - 2.0 * along * ny
        cx, cy = _nearest_post(x, y, c)
    ex, ey = x + velocity[k, 0], y + velocity[k, 1]
    for _ in range(100):
        if x == ex and y == ey:
            break
        hit, hx, hy = _segment_hits_circle(x, y, ex, ey, cx, cy, reach)
        hit_x, hit_y = cx, cy
        if not hit:
            sx, sy = _nearest_post(ex, ey, c)
            if sx != cx or sy != cy:
                hit, hx, hy = _segment_hits_circle(x, y, ex, ey, sx, sy, reach)
                hit_x, hit_y = sx, sy
        if not hit:
            break
        nx, ny = hit_x - hx, hit_y - hy
        norm = math.sqrt(nx * nx + ny * ny)
        nx, ny = nx / max(norm, EPS), ny / max(norm, EPS)
        x, y = hx - EPS * nx, hy - EPS * ny  # a hair away from the post, as rcssserver does
        rx, ry = ex - x, ey - y
        along = rx * nx + ry * ny
        rx, ry = rx - 2.0 * along * nx, ry - 2.0 * along * ny
        ex, ey = x + rx, y + ry
        speed = math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
        heading = math.atan2(ry, rx) if (rx != 0.0 or ry != 0.0) else 0.0
        velocity[k, 0], velocity[k, 1] = speed * math.cos(heading), speed * math.sin(heading)
        cx, cy = _nearest_post(x, y, c)
    return ex, ey


@njit(cache=True)
def _move(position, velocity, accel, radii, draws, noisy, c):
    """``MPObject::_inc`` for every object: u = v + a (accel and speed clipped when there is an
    acceleration), polar noise (length U(0, rand |u|), direction U(-pi, pi)), goal posts, p += u,
    v = decay * u."""
    for k in range(position.shape[0]):
        accel_max = c[BALL_ACCEL_MAX] if k == 0 else c[PLAYER_ACCEL]
        speed_max = c[BALL_SPEED_MAX] if k == 0 else c[PLAYER_SPEED_MAX]
        rand = c[BALL_RAND] if k == 0 else c[PLAYER_RAND]
        decay = c[BALL_DECAY] if k == 0 else c[PLAYER_DECAY]
        ax, ay = accel[k, 0], accel[k, 1]
        if ax != 0.0 or ay != 0.0:
            size = math.sqrt(ax * ax + ay * ay)
            if size > accel_max:
                ax, ay = ax * accel_max / size, ay * accel_max / size
            velocity[k, 0] += ax
            velocity[k, 1] += ay
            speed = math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
            if speed > speed_max:
                velocity[k, 0] *= speed_max / speed
                velocity[k, 1] *= speed_max / speed
        if noisy and rand > 0.0:
            length = draws[k, _MOVE_R] * rand * math.sqrt(velocity[k, 0] ** 2 + velocity[k, 1] ** 2)
            angle = (2.0 * draws[k, _MOVE_ANGLE] - 1.0) * math.pi
            velocity[k, 0] += length * math.cos(angle)
            velocity[k, 1] += length * math.sin(angle)
        ex, ey = _post_bounce(position, velocity, k, radii[k], c)
        position[k, 0], position[k, 1] = ex, ey
        velocity[k, 0] *= decay
        velocity[k, 1] *= decay


@njit(cache=True)
def _hfo_commands(out, position, velocity, body_angle, stamina, effort, c):
    """librcsc's conversions of HFO's actions (rcsc/player/action_effector.cpp), in place; see
    ``sim.actions.server_commands``."""
    reach = c[PLAYER_SIZE] + c[BALL_SIZE] + c[KICKABLE_MARGIN]
    for i in range(out.shape[0]):
        kind = int(out[i, 0])
        vx, vy = velocity[i + 1, 0], velocity[i + 1, 1]
        if kind == _TURN:  # ActionEffector::setTurn
            moment = out[i, 2] * (1.0 + c[INERTIA] * math.sqrt(vx * vx + vy * vy))
            moment = min(max(moment, -c[MAX_MOMENT]), c[MAX_MOMENT])
            out[i, 2] = np.rint(moment * 1000.0) * 0.001
        elif kind == _DASH:  # ActionEffector::setDash, conserve_dash_power
            power = min(max(out[i, 1], c[MIN_DASH]), c[MAX_POWER])
            direction = min(max(out[i, 2], -180.0), 180.0)
            if c[DASH_STEP] > EPS:
                direction = c[DASH_STEP] * np.rint(direction / c[DASH_STEP])
            back = power < 0.0
            # librcsc counts only the stamina left, not the server's extra_stamina (the stamina
            # trace shows the power cut to it)
            if stamina[i] < (-2.0 * power if back else power):
                power = -0.5 * stamina[i] if back else stamina[i]
            rate = dash_direction_rate(direction, c[SIDE_RATE], c[BACK_RATE])
            dash_rate = c[DASH_RATE] * effort[i]
            accel = abs(power * rate * dash_rate)
            if accel > 0.0 and rate > 0.0:
                heading = math.radians(body_angle[i] + direction + (180.0 if back else 0.0))
                cos, sin = math.cos(heading), math.sin(heading)
                ux, uy = vx + accel * cos, vy + accel * sin
                limit = c[PLAYER_SPEED_MAX]
                if ux * ux + uy * uy > limit * limit + 0.0001:  # PlayerType::normalizeAccel
                    along, across = vx * cos + vy * sin, -vx * sin + vy * cos
                    accel = math.sqrt(max(limit * limit - across * across, 0.0)) - along
                power = accel / dash_rate / rate * (-1.0 if back else 1.0)
                power = min(max(power, c[MIN_DASH]), c[MAX_POWER])
            out[i, 1], out[i, 2] = np.rint(power * 1000.0) * 0.001, direction
        elif kind == _KICK:  # PlayerAgent::doKick: not sent out of reach
            dx, dy = position[0, 0] - position[i + 1, 0], position[0, 1] - position[i + 1, 1]
            if dx * dx + dy * dy > reach * reach:
                out[i, 0], out[i, 1], out[i, 2] = float(_NOOP), 0.0, 0.0
            else:  # ActionEffector::setKick (action_effector.cpp:541-568): a negative power kicks with 0
                power = min(max(out[i, 1], 0.0), c[MAX_POWER])
                out[i, 1] = np.rint(power * 1000.0) * 0.001
        elif kind == _CATCH:  # ActionEffector::setCatch
            dx, dy = position[0, 0] - position[i + 1, 0], position[0, 1] - position[i + 1, 1]
            diagonal = math.degrees(math.atan2(c[CATCH_WIDTH] * 0.5, c[CATCH_LENGTH]))
            out[i, 2] = normalize_angle(math.degrees(math.atan2(dy, dx)) - body_angle[i] + diagonal)


@njit(cache=True)
def _ball_push_noise(scale, position_rate, ball_speed, r, c):
    """The polar noise rcssserver adds to a kick's or a tackle's push on the ball (``Player::kick``,
    ``Player::tackle``): length U(0, scale * (position_rate + speed_rate)), direction U(-pi, pi),
    where the faster the ball already moves, the larger ``speed_rate``."""
    speed_rate = 0.5 + 0.5 * ball_speed / (c[BALL_SPEED_MAX] * c[BALL_DECAY])
    max_noise = scale * (position_rate + speed_rate)
    length, angle = r[_KICK_R] * max_noise, (2.0 * r[_KICK_ANGLE] - 1.0) * math.pi
    return length * math.cos(angle), length * math.sin(angle)


@njit(cache=True)
def _actuate(
    actions,
    position,
    velocity,
    accel,
    body_angle,
    stamina,
    effort,
    frozen,
    catch_ban,
    last_ok,
    goalies,
    caught_by,
    draws,
    noisy,
    c,
    kicked,
):
    """rcssserver's actuators (src/player.cpp) for every player: accelerations into ``accel``
    (players 1..n, the ball 0), turns and catches applied at once. ``draws[k]`` are the uniform
    [0, 1) numbers of object k (see ``DRAWS``). Returns the goalie holding the ball (or -1), how
    many players touched the ball (their indices in ``kicked``) and whether a catch succeeded."""
    n = body_angle.shape[0]
    accel[:] = 0.0
    ball_x, ball_y = position[0, 0], position[0, 1]
    ball_speed = math.sqrt(velocity[0, 0] ** 2 + velocity[0, 1] ** 2)
    touched = 0
    catch_now = False
    for i in range(n):
        kind, power, direction = int(actions[i, 0]), actions[i, 1], actions[i, 2]
        if frozen[i] > 0:  # Player::resetCommandFlags: commands are ignored while a tackle lasts
            frozen[i] -= 1
            last_ok[i] = kind == _NOOP
            continue
        ok = True
        px, py = position[i + 1, 0], position[i + 1, 1]
        body = body_angle[i]
        r = draws[i + 1]
        if kind == _DASH:  # Player::dash
            power = min(max(power, c[MIN_DASH]), c[MAX_POWER])
            direction = min(max(direction, -180.0), 180.0)
            if c[DASH_STEP] > EPS:
                direction = c[DASH_STEP] * np.rint(direction / c[DASH_STEP])
            back = power < 0.0
            need = -2.0 * power if back else power
            need = min(need, stamina[i] + c[EXTRA_STAMINA])
            stamina[i] = max(0.0, stamina[i] - need)
            power = -need / 2.0 if back else need
            rate = dash_direction_rate(direction, c[SIDE_RATE], c[BACK_RATE])
            magnitude = abs(effort[i] * power * rate * c[DASH_RATE])
            heading = math.radians(body + direction + (180.0 if back else 0.0))
            accel[i + 1, 0] += magnitude * math.cos(heading)
            accel[i + 1, 1] += magnitude * math.sin(heading)
        elif kind == _TURN:  # Player::turn: the moment, noisy by +-player_rand, damped by speed
            moment = min(max(direction, -c[MAX_MOMENT]), c[MAX_MOMENT])
            if noisy:
                moment *= 1.0 + (2.0 * r[_TURN_DRAW] - 1.0) * c[PLAYER_RAND]
            speed = math.sqrt(velocity[i + 1, 0] ** 2 + velocity[i + 1, 1] ** 2)
            body_angle[i] = normalize_angle(body + moment / (1.0 + c[INERTIA] * speed))
        elif kind == _KICK:  # Player::kick
            dx, dy = ball_x - px, ball_y - py
            reach = c[PLAYER_SIZE] + c[BALL_SIZE] + c[KICKABLE_MARGIN]
            if dx * dx + dy * dy <= reach * reach and caught_by < 0:
                power = min(max(power, c[MIN_POWER]), c[MAX_POWER])
                direction = min(max(direction, -c[MAX_MOMENT]), c[MAX_MOMENT])
                gap = math.sqrt(dx * dx + dy * dy) - c[PLAYER_SIZE] - c[BALL_SIZE]
                dir_diff = abs(normalize_angle(math.degrees(math.atan2(dy, dx)) - body))
                magnitude = power * kick_effective_rate(dir_diff, gap, c[KICK_RATE], c[KICKABLE_MARGIN])
                heading = math.radians(body + direction)
                kx, ky = magnitude * math.cos(heading), magnitude * math.sin(heading)
                if noisy and c[KICK_RAND] > 0:
                    # the worse the ball's position and the faster it moves, the noisier
                    position_rate = 0.5 + 0.25 * (dir_diff / 180.0 + gap / c[KICKABLE_MARGIN])
                    nx, ny = _ball_push_noise(c[KICK_RAND] * power / c[MAX_POWER], position_rate, ball_speed, r, c)
                    kx += nx
                    ky += ny
                accel[0, 0] += kx
                accel[0, 1] += ky
                kicked[touched] = i
                touched += 1
            else:
                ok = False
        elif kind == _TACKLE:  # Player::tackle (the v12+ model)
            # the player ignores the commands of the next tackle_cycles - 1 cycles
            frozen[i] = max(int(c[TACKLE_CYCLES]) - 1, 0)
            dx, dy = ball_x - px, ball_y - py
            radians = math.radians(body)
            along = dx * math.cos(radians) + dy * math.sin(radians)
            across = -dx * math.sin(radians) + dy * math.cos(radians)
            reach = c[TACKLE_DIST] if along > 0 else c[TACKLE_BACK]
            ok = False
            if abs(reach) > 1.0e-5:
                exponent = c[TACKLE_EXPONENT]
                fail = (abs(along) / reach) ** exponent + (abs(across) / c[TACKLE_WIDTH]) ** exponent
                # deterministic mode: a tackle succeeds when it is more likely than not
                ok = fail < 1.0 and (r[_TACKLE_DRAW] < 1.0 - fail if noisy else fail < 0.5)
                if ok and caught_by < 0:
                    angle = min(max(direction, -c[MAX_MOMENT]), c[MAX_MOMENT])
                    strength = c[TACKLE_BACK_POWER] + (c[TACKLE_POWER] - c[TACKLE_BACK_POWER]) * (
                        1.0 - abs(angle) / 180.0
                    )
                    ball_angle = abs(math.degrees(math.atan2(across, along))) if (along or across) else 0.0
                    magnitude = strength * c[TACKLE_RATE] * (1.0 - 0.5 * ball_angle / 180.0)
                    heading = math.radians(body + angle)
                    tx, ty = magnitude * math.cos(heading), magnitude * math.sin(heading)
                    if noisy and c[KICK_RAND] > 0:
                        position_rate = 0.5 + 0.5 * (1.0 - fail)
                        nx, ny = _ball_push_noise(c[KICK_RAND] * c[TACKLE_RAND_FACTOR], position_rate, ball_speed, r, c)
                        tx += nx
                        ty += ny
                    accel[0, 0] += tx
                    accel[0, 1] += ty
                    kicked[touched] = i
                    touched += 1
        elif kind == _CATCH:  # Player::goalieCatch
            ok = False
            if goalies[i] and catch_ban[i] == 0:
                catch_ban[i] = int(c[CATCH_BAN])  # every attempt starts the ban, caught or not
                dx, dy = ball_x - px, ball_y - py
                heading = math.radians(body + min(max(direction, -c[MAX_MOMENT]), c[MAX_MOMENT]))
                along = dx * math.cos(heading) + dy * math.sin(heading)
                across = -dx * math.sin(heading) + dy * math.cos(heading)
                if 0.0 <= along <= c[CATCH_LENGTH] and abs(across) <= c[CATCH_WIDTH] / 2:
                    ok = (r[_CATCH_DRAW] < c[CATCH_PROBABILITY]) if noisy else c[CATCH_PROBABILITY] > 0
                    if ok:
                        # the goalie steps to the ball, stops and faces it
                        distance = math.sqrt(dx * dx + dy * dy)
                        scale = (distance - c[BALL_SIZE] - c[PLAYER_SIZE]) / max(distance, EPS)
                        position[i + 1, 0] += dx * scale
                        position[i + 1, 1] += dy * scale
                        body_angle[i] = math.degrees(math.atan2(dy, dx)) if (dx or dy) else 0.0
                        velocity[i + 1, 0], velocity[i + 1, 1] = 0.0, 0.0
                        caught_by = i
                        catch_now = True
                        kicked[touched] = i
                        touched += 1
                    else:  # a fumble: the ball's velocity mirrored about the catch direction
                        vx, vy = velocity[0, 0], velocity[0, 1]
                        nx, ny = math.cos(heading), math.sin(heading)
                        along_v = vx * nx + vy * ny
                        accel[0, 0] += -2.0 * along_v * nx
                        accel[0, 1] += -2.0 * along_v * ny
        # HFO's last-action flag is whether the API sent the command (Agent::actionImpl): a NOOP, and
        # a KICK librcsc did not send (out of reach, see _hfo_commands), give False
        last_ok[i] = ok and kind != _NOOP
    return caught_by, touched, catch_now


@njit(cache=True)
def _recover(stamina, effort, recovery, catch_ban, c):
    """rcssserver's ``Player::updateStamina`` (without v14's stamina capacity), and the catch ban's
    countdown (``Player::updateCapacity``)."""
    for i in range(stamina.shape[0]):
        if stamina[i] <= c[RECOVER_DEC_THR] * c[STAMINA_MAX]:
            recovery[i] = max(c[RECOVER_MIN], recovery[i] - c[RECOVER_DEC])
        if stamina[i] <= c[EFFORT_DEC_THR] * c[STAMINA_MAX]:
            effort[i] = max(c[EFFORT_MIN], effort[i] - c[EFFORT_DEC])
        if stamina[i] >= c[EFFORT_INC_THR] * c[STAMINA_MAX]:
            effort[i] = min(1.0, effort[i] + c[EFFORT_INC])
        stamina[i] = min(c[STAMINA_MAX], stamina[i] + recovery[i] * c[STAMINA_INC])
        if catch_ban[i] > 0:
            catch_ban[i] -= 1
