"""Gymnasium views of the navigation arenas. Each class docstring is the environment's page."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim.arenas.grid import CELL_PIXELS, GridAction, GridWorld
from sim.arenas.rooms import Camera
from sim.arenas.tasks import TASKS, RoomAction, RoomArena

RENDER_FPS = 10  #: one action per 100 ms


def _rgb(frame: np.ndarray) -> np.ndarray:
    return np.repeat(frame[:, :, None], 3, axis=2)


class GridEnv(gym.Env):
    """Grid navigation from pictures of cell numbers (``touchline/Grid-v0``, ``Grid5/15/30-v0``).

    An N x N grid; cells are numbered from 1 at the bottom-left, row by row, and the agent sees the
    84x84 grey picture of the number of the cell it stands on.

    **Action space** ``Discrete(4)``: 0 up (row + 1), 1 down, 2 left, 3 right.

    **Observation** ``Box(0, 255, (84, 84), uint8)``: black digits on white, the number of the
    current cell. ``info`` holds ``cell``, ``position`` ``(column, row)``, ``steps``, ``target``.

    **Rewards** +1 on reaching the target; -1 for a move off the grid (the agent stays); 0 otherwise.

    **Episode end** terminated on the target; truncated after ``max_steps`` moves.

    **Arguments** ``size`` (N, default 5), ``start`` and ``target`` (cell numbers; default 1 and
    N*N - 1, so the 30 x 30 shortest path is 57 moves), ``max_steps`` (default 8 N),
    ``render_mode`` (``None`` or ``"rgb_array"``). ``reset(options={"start": c, "target": c})``
    changes the cells for that round and the following ones.

    **Bad input** an action that is not an integer in 0..3 (including NaN) raises ``ValueError``.

    **Version history** v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        size: int = 5,
        *,
        start: int | None = None,
        target: int | None = None,
        max_steps: int | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.engine = GridWorld(size, start=start, target=target, max_steps=max_steps)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(len(GridAction))
        self.observation_space = spaces.Box(0, 255, (CELL_PIXELS, CELL_PIXELS), np.uint8)

    def _info(self) -> dict:
        w = self.engine
        return {"cell": w.cell, "position": w.position, "steps": w.steps, "target": w.target_cell}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"start", "target"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; known: start, target")
        self.engine.reset(start=options.get("start"), target=options.get("target"))
        return self.engine.observation().copy(), self._info()

    def step(self, action):
        reward, terminated, truncated = self.engine.step(action)
        return self.engine.observation().copy(), reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode == "rgb_array":
            return _rgb(self.engine.observation())
        return None


class RoomEnv(gym.Env):
    """First-person navigation in randomised rooms (``touchline/RoomFlag-v0``, ``RoomLine-v0``,
    ``RoomObject-v0``, ``RoomDisks-v0``).

    Each round draws a convex room (size, shape, wall/floor/ceiling tones and lighting) and the
    task's layout from the env's generator; the agent sees a 120x90 grey first-person frame.

    **Action space** ``Discrete(4)``: 0 forward (0.1 m), 1 turn left (3 degrees), 2 turn right,
    3 back (0.05 m). Each action is 100 ms. The thesis's CNN uses the first three.

    **Observation** ``Box(0, 255, (90, 120), uint8)``: luminance. ``info`` holds ``outcome``
    (``None`` while running; ``"success"``, ``"time"``, ``"left_line"`` or ``"wrong_object"`` at the
    end), ``frames``, ``collisions`` and ``disks_eaten``.

    **Rewards** +10 on a target (the flag, the trophy, a disk); -1 for bumping into a wall (the move
    is refused); 0 otherwise.

    **Episode end** ``flag``: terminated on the flag, truncated after 500 frames. ``line``: terminated
    on the flag at the line's end or on leaving the line (the agent's centre more than 0.3 m from
    it; a failure); truncated after 5000 frames. ``object``: terminated on the trophy (success) or
    on the decoy (failure); truncated after 500 frames. ``disks``: eaten disks reappear elsewhere;
    truncated after 500 frames; the score is ``disks_eaten``.

    **Arguments** ``task`` (``"flag"``, ``"line"``, ``"object"``, ``"disks"``), ``max_frames``
    (default per task), ``camera`` (a ``sim.arenas.rooms.Camera``), ``render_mode`` (``None`` or
    ``"rgb_array"``).

    **Bad input** an action that is not an integer in 0..3 (including NaN) raises ``ValueError``.

    **Version history** v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        task: str = "flag",
        *,
        max_frames: int | None = None,
        camera: Camera | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if task not in TASKS:
            raise ValueError(f"unknown room task {task!r}; known tasks: {', '.join(TASKS)}")
        self.engine = RoomArena(task, camera=camera, max_frames=max_frames)
        self.render_mode = render_mode
        cam = self.engine.camera
        self.action_space = spaces.Discrete(len(RoomAction))
        self.observation_space = spaces.Box(0, 255, (cam.height, cam.width), np.uint8)
        self._frame: np.ndarray | None = None

    def _info(self) -> dict:
        a = self.engine
        return {
            "outcome": a.outcome,
            "frames": a.frames,
            "collisions": a.collisions,
            "disks_eaten": a.disks_eaten,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"RoomEnv.reset takes no options, got {sorted(options)}")
        self.engine.reset(self.np_random)
        self._frame = self.engine.observation()
        return self._frame, self._info()

    def step(self, action):
        reward, terminated, truncated = self.engine.step(action)
        self._frame = self.engine.observation()
        return self._frame, reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode == "rgb_array" and self._frame is not None:
            return _rgb(self._frame)
        return None
