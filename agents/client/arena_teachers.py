"""The arena teachers by name: policies that read an arena's state, built on the arena (its engine
or env)."""

from __future__ import annotations

from collections.abc import Callable

from sim.policy import Policy
from teachers.navigation import GridTeacher, RoomTeacher

#: policies that read an arena's state, built on the arena (its engine or env): ``touchline play
#: --policy grid-teacher`` builds one on an ``ArenaMirror``, ``touchline serve`` on its own arena
ARENA_TEACHERS: dict[str, Callable[[object], Policy]] = {
    "grid-teacher": GridTeacher,
    "room-teacher": RoomTeacher,
    "room-teacher-memoryless": lambda arena: RoomTeacher(arena, memoryless=True),
}


def arena_teacher(name: str, arena) -> Policy:
    """The arena teacher ``name`` (``ARENA_TEACHERS``) built on ``arena``; ``ValueError`` if unknown."""
    if name not in ARENA_TEACHERS:
        raise ValueError(f"unknown arena teacher {name!r}; known: {', '.join(ARENA_TEACHERS)}")
    return ARENA_TEACHERS[name](arena)


__all__ = ["ARENA_TEACHERS", "arena_teacher"]
