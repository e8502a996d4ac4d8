"""The first-person tasks of the MASH simulator, on Touchline's rooms.

``RoomArena`` is the engine: a room, the agent's pose, a task, and the renderer. Each action lasts
100 ms (one frame). Rewards are MASH's: +10 on a target, -1 on a collision with a wall (the move
is refused and the pose kept). Tasks:

``flag``    reach the flag somewhere in the room; 500 frames.
``line``    follow the directed line on the floor from its start to the flag at its end; leaving the
            line fails the round; 5000 frames.
``object``  reach the trophy, not the decoy (both on pedestals); reaching the decoy fails; 500 frames.
``disks``   eat black floor disks; an eaten disk reappears elsewhere; the score is the number of
            disks eaten in 500 frames (the round only ends on time).

Rooms (size, shape, wall/floor/ceiling tones, lighting) and object positions are drawn per round
from the generator passed to ``reset``.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np

from sim.arenas.grid import checked_action
from sim.arenas.rooms import (
    DECOY_BITMAP,
    FLAG_BITMAP,
    TROPHY_BITMAP,
    Camera,
    RayCaster,
    Room,
    Sprite,
    point_polyline_distance,
    polyline_distance,
    random_room,
)

FRAME_SECONDS = 0.1  #: every action lasts 100 ms
FORWARD_SPEED = 1.0  #: m/s, so one FORWARD moves 0.1 m
BACK_SPEED = 0.5  #: m/s
TURN_STEP_DEG = 3.0  #: MASH's turn per action
AGENT_RADIUS = 0.2  #: closer than this to a wall is a collision
REACH_RADIUS = 0.5  #: a flag, trophy or decoy closer than this is reached
DISK_RADIUS = 0.25
DISK_EAT_RADIUS = 0.4
LINE_HALF_WIDTH = 0.15
LINE_FAIL_DISTANCE = 0.3  #: the agent's centre farther than this from the line leaves it
REWARD_TARGET = 10.0
REWARD_COLLISION = -1.0
PLACEMENT_MARGIN = 1.2  #: objects keep this clearance from walls so straight paths stay free


class RoomAction(IntEnum):
    FORWARD = 0
    TURN_LEFT = 1
    TURN_RIGHT = 2
    BACK = 3


class Outcome:
    SUCCESS = "success"
    TIME = "time"
    LEFT_LINE = "left_line"
    WRONG_OBJECT = "wrong_object"


class Task:
    """What a room holds and when a round ends; subclasses fill ``build`` and ``judge``."""

    name = "task"
    max_frames = 500
    room_size = (5.0, 9.0)

    def build(self, arena: RoomArena, rng: np.random.Generator) -> None:
        raise NotImplementedError

    def judge(self, arena: RoomArena, rng: np.random.Generator) -> tuple[float, bool, str | None]:
        """Reward, terminated, outcome after a move."""
        raise NotImplementedError


def _place_agent(arena: RoomArena, rng: np.random.Generator, away_from: list[np.ndarray], distance: float) -> None:
    for _ in range(1000):
        p = arena.room.random_point(rng, PLACEMENT_MARGIN * 0.5)
        if all(np.linalg.norm(p - q) >= distance for q in away_from):
            arena.position = p
            arena.heading = float(rng.uniform(-math.pi, math.pi))
            return
    raise RuntimeError("could not place the agent")


def _place_object(arena: RoomArena, rng: np.random.Generator, away_from: list[np.ndarray], distance: float):
    for _ in range(1000):
        p = arena.room.random_point(rng, PLACEMENT_MARGIN)
        if all(np.linalg.norm(p - q) >= distance for q in away_from):
            return p
    raise RuntimeError("could not place an object")


class ReachFlag(Task):
    name = "flag"
    max_frames = 500

    def build(self, arena, rng):
        arena.flag = _place_object(arena, rng, [], 0.0)
        _place_agent(arena, rng, [arena.flag], 2.0)
        arena.sprites = [Sprite(*arena.flag, width=0.5, height=1.2, bitmap=FLAG_BITMAP)]

    def judge(self, arena, rng):
        if np.linalg.norm(arena.position - arena.flag) < REACH_RADIUS:
            return REWARD_TARGET, True, Outcome.SUCCESS
        return 0.0, False, None


class FollowLine(Task):
    name = "line"
    max_frames = 5000
    room_size = (9.0, 13.0)

    def build(self, arena, rng):
        room = arena.room
        for _ in range(1000):
            points = [room.random_point(rng, PLACEMENT_MARGIN)]
            direction = rng.uniform(-math.pi, math.pi)
            ok = True
            for _ in range(int(rng.integers(4, 7))):
                for _ in range(50):
                    d = direction + rng.uniform(-1.8, 1.8)
                    length = rng.uniform(1.5, 3.5)
                    p = points[-1] + length * np.array([math.cos(d), math.sin(d)])
                    if room.contains(p, PLACEMENT_MARGIN) and (
                        len(points) < 3
                        or polyline_distance(np.array(points[:-1]), np.array([p, 0.5 * (p + points[-1])]))[0].min()
                        > 1.5
                    ):
                        points.append(p)
                        direction = d
                        break
                else:
                    ok = False
                    break
            if ok:
                break
        arena.line = np.array(points)
        # Painted from dark to a lighter grey so that the line's direction is visible.
        room.paint_polyline(arena.line, LINE_HALF_WIDTH, 20.0, 70.0)
        arena.flag = arena.line[-1].copy()
        arena.position = arena.line[0].copy()
        first = arena.line[1] - arena.line[0]
        arena.heading = math.atan2(first[1], first[0])
        arena.sprites = [Sprite(*arena.flag, width=0.5, height=1.2, bitmap=FLAG_BITMAP)]

    def judge(self, arena, rng):
        if np.linalg.norm(arena.position - arena.flag) < REACH_RADIUS:
            return REWARD_TARGET, True, Outcome.SUCCESS
        if point_polyline_distance(arena.line, arena.position) > LINE_FAIL_DISTANCE:
            return 0.0, True, Outcome.LEFT_LINE
        return 0.0, False, None


class ReachObject(Task):
    name = "object"
    max_frames = 500

    def build(self, arena, rng):
        arena.trophy = _place_object(arena, rng, [], 0.0)
        arena.decoy = _place_object(arena, rng, [arena.trophy], 2.0)
        _place_agent(arena, rng, [arena.trophy, arena.decoy], 1.5)
        arena.sprites = [
            Sprite(*arena.trophy, width=0.6, height=0.9, bitmap=TROPHY_BITMAP),
            Sprite(*arena.decoy, width=0.6, height=0.9, bitmap=DECOY_BITMAP),
        ]

    def judge(self, arena, rng):
        if np.linalg.norm(arena.position - arena.trophy) < REACH_RADIUS:
            return REWARD_TARGET, True, Outcome.SUCCESS
        if np.linalg.norm(arena.position - arena.decoy) < REACH_RADIUS:
            return 0.0, True, Outcome.WRONG_OBJECT
        return 0.0, False, None


class EatDisks(Task):
    name = "disks"
    max_frames = 500
    disks = 4

    def build(self, arena, rng):
        arena.disks = []
        _place_agent(arena, rng, [], 0.0)
        for _ in range(self.disks):
            self._add_disk(arena, rng)
        arena.sprites = []

    def _add_disk(self, arena, rng):
        p = _place_object(arena, rng, [arena.position, *arena.disks], 1.0)
        arena.disks.append(p)
        arena.room.paint_disk(p, DISK_RADIUS, 10.0)

    def judge(self, arena, rng):
        reward = 0.0
        for i, disk in enumerate(list(arena.disks)):
            if np.linalg.norm(arena.position - disk) < DISK_EAT_RADIUS:
                arena.room.paint_disk(disk, DISK_RADIUS, None)
                arena.disks.pop(i)
                self._add_disk(arena, rng)
                arena.disks_eaten += 1
                reward += REWARD_TARGET
                break
        return reward, False, None


TASKS: dict[str, type[Task]] = {t.name: t for t in (ReachFlag, FollowLine, ReachObject, EatDisks)}


class RoomArena:
    """One agent in a first-person room with a task; ``reset(rng)`` draws a new room and layout."""

    def __init__(self, task: str = "flag", *, camera: Camera | None = None, max_frames: int | None = None) -> None:
        if task not in TASKS:
            raise ValueError(f"unknown room task {task!r}; known tasks: {', '.join(TASKS)}")
        self.task = TASKS[task]()
        self.max_frames = self.task.max_frames if max_frames is None else int(max_frames)
        if self.max_frames < 1:
            raise ValueError(f"max_frames must be >= 1, got {max_frames!r}")
        self.renderer = RayCaster(camera)
        self.camera = self.renderer.camera
        self.rng = np.random.default_rng()
        self.done = True

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.room: Room = random_room(rng, size_range=self.task.room_size)
        self.position = np.zeros(2)
        self.heading = 0.0
        self.sprites: list[Sprite] = []
        self.flag = self.trophy = self.decoy = self.line = None
        self.disks: list[np.ndarray] = []
        self.disks_eaten = 0
        self.frames = 0
        self.collisions = 0
        self.outcome: str | None = None
        self.done = False
        self.task.build(self, rng)

    def observation(self) -> np.ndarray:
        return self.renderer.render(self.room, self.position, self.heading, self.sprites)

    def step(self, action) -> tuple[float, bool, bool]:
        """Apply one 100 ms action; returns ``(reward, terminated, truncated)``."""
        action = checked_action(action, len(RoomAction))
        if self.done:
            raise RuntimeError("step() called on a finished round; call reset() first")
        reward = 0.0
        if action in (RoomAction.TURN_LEFT, RoomAction.TURN_RIGHT):
            turn = math.radians(TURN_STEP_DEG) * (1 if action == RoomAction.TURN_LEFT else -1)
            self.heading = (self.heading + turn + math.pi) % (2 * math.pi) - math.pi
        else:
            speed = FORWARD_SPEED if action == RoomAction.FORWARD else -BACK_SPEED
            step = speed * FRAME_SECONDS
            moved = self.position + step * np.array([math.cos(self.heading), math.sin(self.heading)])
            if self.room.contains(moved, AGENT_RADIUS):
                self.position = moved
            else:
                self.collisions += 1
                reward += REWARD_COLLISION
        self.frames += 1
        task_reward, terminated, outcome = self.task.judge(self, self.rng)
        reward += task_reward
        truncated = not terminated and self.frames >= self.max_frames
        if truncated:
            outcome = Outcome.TIME
        self.outcome = outcome
        self.done = terminated or truncated
        return reward, terminated, truncated
