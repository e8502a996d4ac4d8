"""Deep active imitation: play, and ask the teacher only where the network is unsure.

During a round the network's action distribution is computed for every frame. When its entropy is
ABOVE ``threshold`` (low confidence) the teacher is queried: its action is performed and the pair
(frame, teacher action) is stored; otherwise the network's own action is performed. After a batch
of rounds the network is retrained on the augmented set. (The thesis's pseudo-code states the
comparison the other way round; its text, and this code, query on high entropy.)

The teacher must not depend on memory, since it is asked about isolated frames of rounds it did not
steer: use ``RoomTeacher(..., memoryless=True)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim.arenas.tasks import RoomArena
from sim.policy import Policy


def entropy(probabilities: np.ndarray) -> np.ndarray:
    """Shannon entropy in nats along the last axis."""
    p = np.clip(np.asarray(probabilities, dtype=np.float64), 1e-12, 1.0)
    return -(p * np.log(p)).sum(axis=-1)


@dataclass
class QueryLog:
    frames: list[np.ndarray] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    steps: int = 0  #: frames played
    queried_steps: list[int] = field(default_factory=list)  #: indices of the frames that were queried

    @property
    def queries(self) -> int:
        return len(self.actions)


def _pose(arena: RoomArena) -> tuple[float, float, float]:
    heading = (arena.heading + math.pi) % (2 * math.pi) - math.pi
    return (round(arena.position[0], 6), round(arena.position[1], 6), round(heading, 6))


def play_with_queries(
    arena: RoomArena,
    probabilities: Callable[[np.ndarray], np.ndarray],
    teacher: Policy,
    *,
    threshold: float,
    log: QueryLog | None = None,
    stop_loops: bool = True,
) -> QueryLog:
    """Play one round from the arena's current state, querying the teacher above ``threshold``.

    ``probabilities`` maps one frame (h, w) to the network's action distribution. With
    ``stop_loops`` a round that comes back to a pose it held before is stopped as a time-out:
    network and teacher both decide from the current frame alone, so it would repeat itself until
    the time limit without asking anything new.
    """
    log = log or QueryLog()
    seen = {_pose(arena)}
    eaten = arena.disks_eaten
    while not arena.done:
        frame = arena.observation()
        p = probabilities(frame)
        if entropy(p) > threshold:
            action = int(teacher.act(frame))
            log.frames.append(frame)
            log.actions.append(action)
            log.queried_steps.append(log.steps)
        else:
            action = int(np.argmax(p))
        arena.step(action)
        log.steps += 1
        if stop_loops and not arena.done:
            if arena.disks_eaten != eaten:
                eaten = arena.disks_eaten
                seen.clear()
            pose = _pose(arena)
            if pose in seen:
                arena.done, arena.outcome = True, "time"
            seen.add(pose)
    return log
