"""Navigation side arenas: the numbered grid and the first-person rooms (see docs/NAVIGATION.md).

``ENV_IDS`` names the Gymnasium ids below; ``import teachers`` registers them (``teachers.envs``, the one
place that registers Touchline's ids), and ``gymnasium.make("teachers:touchline/Grid-v0")`` imports it
on demand.

- ``touchline/Grid-v0``: N x N grid, ``size`` keyword (default 5); ``Grid5-v0``, ``Grid15-v0``,
  ``Grid30-v0`` fix the size
- ``touchline/RoomFlag-v0``: reach the flag, 500 frames
- ``touchline/RoomLine-v0``: follow the line, 5000 frames; leaving it fails
- ``touchline/RoomObject-v0``: reach the trophy, not the decoy, 500 frames
- ``touchline/RoomDisks-v0``: eat disks for 500 frames
"""

from __future__ import annotations

from sim.arenas.envs import GridEnv, RoomEnv
from sim.arenas.grid import GridAction, GridWorld
from sim.arenas.tasks import TASKS, RoomAction, RoomArena

__all__ = ["GridEnv", "RoomEnv", "GridWorld", "GridAction", "RoomArena", "RoomAction", "TASKS", "ENV_IDS"]

#: id -> (the class in sim.arenas.envs, its keyword arguments)
ENV_IDS: dict[str, tuple[str, dict]] = {
    "touchline/Grid-v0": ("GridEnv", {}),
    "touchline/Grid5-v0": ("GridEnv", {"size": 5}),
    "touchline/Grid15-v0": ("GridEnv", {"size": 15}),
    "touchline/Grid30-v0": ("GridEnv", {"size": 30}),
    "touchline/RoomFlag-v0": ("RoomEnv", {"task": "flag"}),
    "touchline/RoomLine-v0": ("RoomEnv", {"task": "line"}),
    "touchline/RoomObject-v0": ("RoomEnv", {"task": "object"}),
    "touchline/RoomDisks-v0": ("RoomEnv", {"task": "disks"}),
}
