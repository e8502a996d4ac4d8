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


def play_with_queries(
    arena: RoomArena,
    probabilities: Callable[[np.ndarray], np.ndarray],
    teacher: Policy,
    *,
    threshold: float,
    log: QueryLog | None = None,
) -> QueryLog:
    """Play one round from the arena's current state, querying the teacher above ``threshold``.

    ``probabilities`` maps one frame (h, w) to the network's action distribution.
    """
    log = log or QueryLog()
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
    return log
