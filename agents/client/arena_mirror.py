"""The served arena, copied on the agent's side: ``ArenaMirror`` lets a policy that reads an arena's
state (the navigation teachers) play an arena seat over the network::

    with Client(connect=["tcp/127.0.0.1:7450"]) as client:
        seat = client.join()
        mirror = ArenaMirror(seat.arena)
        rounds = client.play(resolve_policy("grid-teacher", arena=mirror.env), mirror=mirror)

(``agents.policies.resolve_policy`` builds the arena teachers of ``teachers.ARENA_TEACHERS``.)
"""

from __future__ import annotations

import numpy as np

from agents.client.network import Message
from sim.server import make_arena_env


class MirrorDiverged(RuntimeError):
    """A frame from the server differs from the mirror's: the two arenas are not the same."""


class ArenaMirror:
    """The served arena, copied on the agent's side for policies that read its state (the navigation
    teachers, which play MASH's oracle and never look at pixels). It is reset with each round's
    seed and stepped with the actions this agent played, by cycle number, so it stays the server's
    arena; every frame that arrives is checked against the mirror's own (``MirrorDiverged``)."""

    def __init__(self, arena: dict):
        self.env = make_arena_env(arena["task"], arena.get("kwargs"))
        self.cycle = 0
        self.actions: dict[int, int] = {}
        self.frame: np.ndarray | None = None

    def reset(self, seed: int) -> None:
        self.frame, _ = self.env.reset(seed=seed)
        self.cycle, self.actions = 0, {}

    def follow(self, message: Message) -> None:
        """Catch up with the server's cycle ``message.cycle`` and check its frame."""
        while self.cycle < message.cycle:
            self.frame = self.env.step(self.actions.pop(self.cycle))[0]
            self.cycle += 1
        if not np.array_equal(self.frame, message.observation):
            raise MirrorDiverged(
                f"trial {message.trial} cycle {message.cycle}: the server's frame is not the "
                "mirror's (another arena version, or an action the server did not play)"
            )

    def played(self, cycle: int, action) -> None:
        self.actions[cycle] = action


__all__ = ["ArenaMirror", "MirrorDiverged"]
