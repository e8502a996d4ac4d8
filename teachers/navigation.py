"""Teachers for the navigation arenas: they read the arena's privileged state, not the pixels.

- ``GridTeacher``: the shortest path on the grid (columns first, then rows).
- ``RoomTeacher``: the oracle of each first-person task (what MASH's teacher provides): it knows
  where the flag, the trophy, the decoy, the line and the disks are. With ``memoryless=True`` it
  decides only from what is in view now (inside the horizontal field of view), and turns left when
  nothing useful is in view; active imitation needs such a teacher, whose action does not depend on
  what it saw before.

All of them implement ``sim.policy.Policy``: ``act(observation)`` ignores the observation and reads
the arena they were built on (an engine or its Gymnasium env).
"""

from __future__ import annotations

import math

import numpy as np

from sim.arenas.grid import GridAction, GridWorld
from sim.arenas.rooms import polyline_distance
from sim.arenas.tasks import AGENT_RADIUS, RoomAction, RoomArena
from sim.policy import Policy

#: a target within this bearing (degrees) counts as straight ahead: one of MASH's 3 degree turns, so
#: a turn always brings the bearing inside it (the teacher never oscillates) and a learner that errs
#: at its edge cannot fall into a left-right two-cycle; the band is 5 columns of a 60x45 frame
#: (docs/results/navigation.md, "Why the CNN did not fit", measures the 1.5 degrees used before)
AIM_TOLERANCE_DEG = 3.0
DETOUR_TRIGGER = 1.0  #: the decoy this close to the straight path is avoided
DETOUR_OFFSET = 1.1  #: the detour passes this far from the decoy
VERTEX_REACHED = 0.1  #: a line corner this close is done


def _engine(arena, kind):
    engine = getattr(getattr(arena, "unwrapped", arena), "engine", arena)
    if not isinstance(engine, kind):
        raise TypeError(f"expected a {kind.__name__} or its env, got {type(arena).__name__}")
    return engine


class GridTeacher(Policy):
    """Moves along a shortest path to the target: columns first, then rows."""

    name = "grid-teacher"

    def __init__(self, arena) -> None:
        self.arena = arena

    def act(self, observation=None) -> int:
        world: GridWorld = _engine(self.arena, GridWorld)
        (column, row), (target_column, target_row) = world.position, world.target
        if column != target_column:
            return int(GridAction.RIGHT if target_column > column else GridAction.LEFT)
        if row != target_row:
            return int(GridAction.UP if target_row > row else GridAction.DOWN)
        return int(GridAction.UP)  # on the target already: any move (the round has ended)


def bearing(arena: RoomArena, point) -> float:
    """Angle from the agent's heading to ``point``, in (-pi, pi], positive = to the left."""
    d = np.asarray(point) - arena.position
    angle = math.atan2(d[1], d[0]) - arena.heading
    return (angle + math.pi) % (2 * math.pi) - math.pi


def steer(arena: RoomArena, point, tolerance: float = math.radians(AIM_TOLERANCE_DEG)) -> int:
    """Turn in place towards ``point`` until it is within ``tolerance`` (radians), then go forward."""
    angle = bearing(arena, point)
    if angle > tolerance:
        return int(RoomAction.TURN_LEFT)
    if angle < -tolerance:
        return int(RoomAction.TURN_RIGHT)
    return int(RoomAction.FORWARD)


def in_view(arena: RoomArena, point) -> bool:
    """Inside the horizontal field of view (items at the agent's feet included)."""
    return abs(bearing(arena, point)) <= math.radians(arena.camera.horizontal_fov_deg) / 2


class RoomTeacher(Policy):
    """The oracle for the arena's task; ``memoryless`` restricts it to what is in view;
    ``aim_tolerance_deg``: the bearing within which it walks instead of turning."""

    def __init__(self, arena, *, memoryless: bool = False, aim_tolerance_deg: float = AIM_TOLERANCE_DEG) -> None:
        if not (isinstance(aim_tolerance_deg, int | float) and 0.0 < aim_tolerance_deg < 90.0):
            raise ValueError(f"aim_tolerance_deg must be a number in (0, 90) degrees, got {aim_tolerance_deg!r}")
        self.arena = arena
        self.memoryless = memoryless
        self.tolerance = math.radians(aim_tolerance_deg)
        self.name = "room-teacher-memoryless" if memoryless else "room-teacher"

    def steer(self, arena: RoomArena, point) -> int:
        return steer(arena, point, self.tolerance)

    def act(self, observation=None) -> int:
        arena: RoomArena = _engine(self.arena, RoomArena)
        point = self.aim(arena)
        return int(RoomAction.TURN_LEFT) if point is None else self.steer(arena, point)

    def aim(self, arena: RoomArena):
        """The point the teacher steers at now, or None when it searches (turns left)."""
        return getattr(self, "_" + arena.task.name)(arena)

    def _flag(self, arena: RoomArena):
        if self.memoryless and not in_view(arena, arena.flag):
            return None
        return arena.flag

    def _object(self, arena: RoomArena):
        trophy, decoy = arena.trophy, arena.decoy
        if self.memoryless and not in_view(arena, trophy):
            return None
        if self.memoryless and not in_view(arena, decoy):
            return trophy
        return self._detour(arena, trophy, decoy)

    def _detour(self, arena: RoomArena, trophy, decoy):
        """The trophy, or a point beside the decoy when the decoy is on the way."""
        path = trophy - arena.position
        length = float(np.linalg.norm(path))
        if np.linalg.norm(decoy - arena.position) >= length:
            return trophy
        gap, _ = polyline_distance(np.array([arena.position, trophy]), decoy)
        if gap[0] >= DETOUR_TRIGGER:
            return trophy
        direction = path / length
        perpendicular = np.array([-direction[1], direction[0]])
        rel = decoy - arena.position
        side = -1.0 if direction[0] * rel[1] - direction[1] * rel[0] > 0 else 1.0
        for sign in (side, -side):
            point = decoy + sign * DETOUR_OFFSET * perpendicular
            if arena.room.contains(point, AGENT_RADIUS + 0.2):
                return point
        return trophy

    def _line(self, arena: RoomArena):
        # Aim at the far end of the segment the agent is on (the next corner once this one is
        # reached); both variants use only the line around the agent, which is in view.
        line = arena.line
        a, b = line[:-1], line[1:]
        rel = arena.position - a
        seg = b - a
        s = np.clip((rel * seg).sum(axis=1) / (seg * seg).sum(axis=1), 0.0, 1.0)
        gaps = np.linalg.norm(rel - s[:, None] * seg, axis=1)
        k = int(gaps.argmin())
        target = line[k + 1]
        if np.linalg.norm(target - arena.position) < VERTEX_REACHED and k + 2 < len(line):
            target = line[k + 2]
        return target

    def _disks(self, arena: RoomArena):
        disks = [d for d in arena.disks if not self.memoryless or in_view(arena, d)]
        if not disks:
            return None

        # Nearest by the time it takes: turning costs 3 degrees per frame, walking 0.1 m per frame.
        def cost(d):
            return abs(bearing(arena, d)) / math.radians(3.0) + np.linalg.norm(d - arena.position) / 0.1

        return min(disks, key=cost)
